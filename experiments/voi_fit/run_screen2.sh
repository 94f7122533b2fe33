#!/bin/bash
# Second screen: Huber's delta, and a weight average (EMA) against the noisy val curve.
set -e
cd "$(dirname "$0")/../.."
V=experiments/voi_fit
python $V/train_variant.py huber5 --loss huber --delta 5 > $V/logs/huber5.log 2>&1
python $V/train_variant.py huber20 --loss huber --delta 20 > $V/logs/huber20.log 2>&1
python $V/train_variant.py ema0.999 --ema 0.999 > $V/logs/ema0.999.log 2>&1
python $V/train_variant.py huber10_ema0.999 --loss huber --delta 10 --ema 0.999 > $V/logs/huber10_ema0.999.log 2>&1
