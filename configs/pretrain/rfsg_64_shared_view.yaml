# The same shared-view pretraining with RFSG's fusion (SCA + WDM), for the FiLM-vs-RFSG curve of
# issue 22 item 4: does goal-guided spatial attention learn "where" faster than FiLM's channel modulation?
base: film_64_shared_view.yaml
model:
  fusion: rfsg
train:
  run_dir: runs/pretrain_rfsg_64_sv
