# EXPERIMENT, not shipped (README, Results: world-position features for V_I did not help).
# V_I network for LSP-AIG on parallel: the base policy's goal-offset graphs plus each
# node's world position (the LSP network does not read them; not in the paper; README, Results):
#   python -m lsp_aig_mj.train scenarios/train/parallel_voi_position.yaml
# Data (needs the base policy models/parallel/lsp_gnn_offset.pt):
#   python -m lsp_aig_mj.datagen scenarios/parallel.yaml --labels voi --model models/parallel/lsp_gnn_offset.pt
#   --seeds 0:120 --voi-every 5 --workers 2 --set datagen.graph.position_features=true --out data/parallel/voi_position
environment: parallel
kind: voi
data: data/parallel/voi_position
out: logs/experiments/parallel_position/voi_position.pt
steps: 8000
vi_loss: l2  # the mean V_I (Eq. 3), as jint and ring
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as voi_offset.pt
layers: 4
heads: 2
