# V_I network for LSP-AIG on Parallel-Hallway without view blocks, both start
# rules (as parallel_lsp_mixed.yaml; base policy models/parallel/lsp_gnn_mixed.pt):
#   python -m lsp_aig_mj.train scenarios/train/parallel_voi_mixed.yaml
# Data:
#   python -m lsp_aig_mj.datagen scenarios/parallel.yaml --labels voi
#     --model models/parallel/lsp_gnn_mixed.pt --seeds 0:120 --voi-every 5 --workers 2
#     --set environment.params.block_margin_cells=10 --out data/parallel_mixed/voi
#   python -m lsp_aig_mj.datagen scenarios/parallel_near_goal.yaml --labels voi
#     --model models/parallel/lsp_gnn_mixed.pt --seeds 300:360 --voi-every 5 --workers 2
#     --out data/parallel_mixed/voi
environment: parallel
kind: voi
data: data/parallel_mixed/voi
out: models/parallel/voi_mixed.pt
steps: 8000
vi_loss: l2  # the mean V_I (Eq. 3), as jint and ring
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true
layers: 4
heads: 2
