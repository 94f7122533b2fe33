# LSP-GNN for Parallel-Hallway with the lab's view blocks (scenarios/parallel_blocked.yaml):
# goal-offset node features (the scenario's datagen.graph), 300 maps with the lab's
# start rule (start in the top hallway, goal in the bottom one).
#   python -m lsp_aig_mj.train scenarios/train/parallel_blocked_lsp.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel_blocked.yaml --seeds 0:300 --workers 2
environment: parallel
kind: lsp
data: data/any_hallway/lsp
out: experiments/parallel_balance/models/lsp_gnn.pt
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
