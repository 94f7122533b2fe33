# LSP-GNN for parallel on the paper's 7 node features (the shipped default is
# parallel_lsp_offset.yaml): python -m lsp_aig_mj.train scenarios/train/parallel_lsp.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
#   --set datagen.graph.goal_offset_features=false --out data/parallel/lsp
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
context: true  # as jint and ring (on the pre-block world: val P_S AUC 0.952 against 0.929 for width 32, same 400 maps)
layers: 4
heads: 2
