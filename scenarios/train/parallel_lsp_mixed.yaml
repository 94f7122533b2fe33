# LSP-GNN for Parallel-Hallway without view blocks, trained on both start rules:
# the 300 maps of parallel_lsp_open.yaml (start in the top hallway, goal in the
# bottom one) plus 150 near-goal maps (scenarios/parallel_near_goal.yaml: start
# and goal in the bottom and middle hallways, either way round). Trained on the
# first rule only, the network had never seen a goal in the middle hallway and
# gave every frontier P_S ~ 0 there (README, Results; docs/NOTES.md).
#   python -m lsp_aig_mj.train scenarios/train/parallel_lsp_mixed.yaml
# Data (the first command is parallel_lsp_open.yaml's; the second adds to its folder):
#   python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
#     --set environment.params.block_margin_cells=10 --out data/parallel_mixed/lsp
#   python -m lsp_aig_mj.datagen scenarios/parallel_near_goal.yaml --seeds 300:450
#     --workers 2 --out data/parallel_mixed/lsp
environment: parallel
kind: lsp
data: data/parallel_mixed/lsp
out: models/parallel/lsp_gnn_mixed.pt
steps: 10000
batch_size: 8
lr: 0.001
lr_decay_every: 4000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true
layers: 4
heads: 2
