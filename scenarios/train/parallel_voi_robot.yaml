# EXPERIMENT, not shipped (README, Results: robot-offset node features did not help).
# V_I network for LSP-AIG on parallel, goal- and robot-offset graphs (not in the paper; README, Results):
#   python -m lsp_aig_mj.train scenarios/train/parallel_voi_robot.yaml
# Data (needs the base policy logs/experiments/parallel_robot/lsp_gnn_robot.pt):
#   python -m lsp_aig_mj.datagen scenarios/parallel.yaml --labels voi --model logs/experiments/parallel_robot/lsp_gnn_robot.pt
#   --seeds 0:120 --voi-every 5 --workers 2 --set datagen.graph.robot_offset_features=true --out data/parallel/voi_robot
environment: parallel
kind: voi
data: data/parallel/voi_robot
out: logs/experiments/parallel_robot/voi_robot.pt
steps: 8000
vi_loss: l2  # the mean V_I (Eq. 3), as jint and ring
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as ring: on 200 maps val RMSE 32.3 m vs 32.6 for width 32 without context (mean: 34.6)
layers: 4
heads: 2
