#!/bin/bash
# Third screen: a smaller Huber delta, and delta 5 with the weight average.
set -e
cd "$(dirname "$0")/../.."
V=experiments/voi_fit
python $V/train_variant.py huber2 --loss huber --delta 2 > $V/logs/huber2.log 2>&1
python $V/train_variant.py huber5_ema0.999 --loss huber --delta 5 --ema 0.999 > $V/logs/huber5_ema0.999.log 2>&1
