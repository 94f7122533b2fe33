# V_I network for LSP-AIG on the study's world (parallel_any_hallway.yaml beside this
# file), labelled under the base policy experiments/parallel_balance/models/lsp_gnn.pt
# on 120 maps:
#   python -m lsp_aig_mj.train experiments/parallel_balance/train_voi.yaml
# Data: python -m lsp_aig_mj.datagen experiments/parallel_balance/parallel_any_hallway.yaml
#   --labels voi --model experiments/parallel_balance/models/lsp_gnn.pt --seeds 0:120
#   --voi-every 5 --workers 2 --out data/any_hallway/voi
environment: parallel
kind: voi
data: data/any_hallway/voi
out: experiments/parallel_balance/models/voi.pt
steps: 8000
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
