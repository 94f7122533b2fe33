# V_I network for LSP-AIG on Parallel-Hallway without view blocks (README, Results),
# otherwise as parallel_voi_offset.yaml:
#   python -m lsp_aig_mj.train scenarios/train/parallel_voi_open.yaml
# Data (needs the base policy models/parallel/lsp_gnn_open.pt; the shipped data was made
# with its first training run, written to logs/experiments/parallel_open/lsp_gnn.pt,
# byte for byte the same file):
#   python -m lsp_aig_mj.datagen scenarios/parallel.yaml --labels voi
#   --model models/parallel/lsp_gnn_open.pt --seeds 0:120 --voi-every 5 --workers 2
#   --set environment.params.block_margin_cells=10 --out data/parallel_open/voi
environment: parallel
kind: voi
data: data/parallel_open/voi
out: models/parallel/voi_open.pt
steps: 8000
vi_loss: l2  # the mean V_I (Eq. 3), as jint and ring
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as ring: on 200 maps val RMSE 32.3 m vs 32.6 for width 32 without context (mean: 34.6)
layers: 4
heads: 2
