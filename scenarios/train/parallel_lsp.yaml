# LSP-GNN for Parallel-Hallway (scenarios/parallel.yaml, parallel_near_goal.yaml):
# goal-offset node features (the scenario's datagen.graph), 300 maps of the shipped
# world (starts in all three hallways, so near-goal starts are in the data).
#   python -m lsp_aig_mj.train scenarios/train/parallel_lsp.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
environment: parallel
kind: lsp
data: data/parallel/lsp
out: models/parallel/lsp_gnn.pt
steps: 10000
batch_size: 8
lr: 0.001
lr_decay_every: 4000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as jint and ring
layers: 4
heads: 2
