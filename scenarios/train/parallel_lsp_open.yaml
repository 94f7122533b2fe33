# LSP-GNN for Parallel-Hallway without view blocks in the red rooms
# (environment.params.block_margin_cells=10; README, Results), otherwise as
# parallel_lsp_offset.yaml:
#   python -m lsp_aig_mj.train scenarios/train/parallel_lsp_open.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
#   --set environment.params.block_margin_cells=10 --out data/parallel_open/lsp
environment: parallel
kind: lsp
data: data/parallel_open/lsp
out: models/parallel/lsp_gnn_open.pt
steps: 10000
batch_size: 8
lr: 0.001
lr_decay_every: 4000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as jint and ring (on the pre-block world: val P_S AUC 0.952 against 0.929 for width 32, same 400 maps)
layers: 4
heads: 2
