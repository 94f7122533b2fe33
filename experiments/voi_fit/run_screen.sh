#!/bin/bash
# The one-cause-at-a-time screen (each run: the shipped recipe plus one change), run in sequence.
set -e
cd "$(dirname "$0")/../.."
V=experiments/voi_fit
python $V/train_variant.py wd0.05 --wd 0.05 > $V/logs/wd0.05.log 2>&1
python $V/train_variant.py hidden32 --hidden 32 > $V/logs/hidden32.log 2>&1
python $V/train_variant.py dropout0.2 --dropout 0.2 > $V/logs/dropout0.2.log 2>&1
python $V/train_variant.py huber10 --loss huber --delta 10 > $V/logs/huber10.log 2>&1
python $V/train_variant.py clip0.005 --clip-q 0.005 > $V/logs/clip0.005.log 2>&1
