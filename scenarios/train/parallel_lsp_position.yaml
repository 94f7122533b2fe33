# EXPERIMENT, not shipped (README, Results: position features made the LSP network worse).
# LSP-GNN for parallel with goal-offset and world-position node features (not in the paper):
#   python -m lsp_aig_mj.train scenarios/train/parallel_lsp_position.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
#   --set datagen.graph.goal_offset_features=true --set datagen.graph.position_features=true
#   --out data/parallel/lsp_position
environment: parallel
kind: lsp
data: data/parallel/lsp_position
out: logs/experiments/parallel_position/lsp_gnn_position.pt
steps: 10000
batch_size: 8
lr: 0.001
lr_decay_every: 4000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as lsp_gnn_offset.pt
layers: 4
heads: 2
