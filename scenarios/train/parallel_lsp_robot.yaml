# EXPERIMENT, not shipped (README, Results: robot-offset node features did not help).
# LSP-GNN for parallel with goal- and robot-offset node features (not in the paper; README, Results):
#   python -m lsp_aig_mj.train scenarios/train/parallel_lsp_robot.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --seeds 0:300 --workers 2
#   --set datagen.graph.robot_offset_features=true --out data/parallel/lsp_robot
environment: parallel
kind: lsp
data: data/parallel/lsp_robot
out: logs/experiments/parallel_robot/lsp_gnn_robot.pt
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
