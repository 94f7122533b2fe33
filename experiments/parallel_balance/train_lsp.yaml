# LSP-GNN for the study's world (parallel_any_hallway.yaml beside this file: the lab's
# view blocks, the start's hallway drawn): goal-offset node features, 300 maps.
#   python -m lsp_aig_mj.train experiments/parallel_balance/train_lsp.yaml
# Data: python -m lsp_aig_mj.datagen experiments/parallel_balance/parallel_any_hallway.yaml
#   --seeds 0:300 --workers 2 --out data/any_hallway/lsp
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
