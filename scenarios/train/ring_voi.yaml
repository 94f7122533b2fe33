# V_I network for LSP-AIG on ring: python -m lsp_aig_mj.train scenarios/train/ring_voi.yaml
# Data (needs the base policy models/ring/lsp_gnn.pt):
#   python -m lsp_aig_mj.datagen scenarios/ring.yaml --labels voi --model models/ring/lsp_gnn.pt --seeds 0:80 --voi-every 5 --workers 2
environment: ring
kind: voi
data: data/ring/voi
out: models/ring/voi.pt
steps: 6000
vi_loss: l2  # the mean V_I (Eq. 3), as jint
batch_size: 8
lr: 0.001
lr_decay_every: 2500
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as the base network
layers: 4
heads: 2
