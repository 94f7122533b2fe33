# V_I network for LSP-AIG on jint: python -m lsp_aig_mj.train scenarios/train/jint_voi.yaml
# Data (needs the base policy models/jint/lsp_gnn.pt):
#   python -m lsp_aig_mj.datagen scenarios/jint.yaml --labels voi --model models/jint/lsp_gnn.pt --seeds 0:300 --voi-every 2 --workers 2
environment: jint
kind: voi
data: data/jint/voi
out: models/jint/voi.pt
steps: 8000
vi_loss: l2  # the mean V_I (Eq. 3); with l1 the net predicts the median, 0 (val MAE = predicting 0)
batch_size: 8
lr: 0.001
lr_decay_every: 3000
lr_decay: 0.5
val_fraction: 0.1
seed: 0
hidden: 64
context: true  # as the base network (scenarios/train/jint_lsp.yaml)
layers: 4
heads: 2
