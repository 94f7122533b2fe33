# V_I network for LSP-AIG on Parallel-Hallway (scenarios/parallel.yaml,
# parallel_near_goal.yaml), labelled under the base policy models/parallel/lsp_gnn.pt
# on the first 300 training maps:
#   python -m lsp_aig_mj.train scenarios/train/parallel_voi.yaml
# Data: python -m lsp_aig_mj.datagen scenarios/parallel.yaml --labels voi
#   --model models/parallel/lsp_gnn.pt --seeds 0:300 --voi-every 5 --workers 2
environment: parallel
kind: voi
data: data/parallel/voi
out: models/parallel/voi.pt
steps: 2250  # the least val RMSE; later the largest labels are learned by heart (experiments/voi_fit, voi_data)
vi_loss: l2  # the mean V_I (Eq. 3), as jint and ring
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as the base network
layers: 4
heads: 2
