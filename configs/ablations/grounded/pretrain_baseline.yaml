# The component ablation of issue 23 item 4 (Tab. III's rows) at one fixed, small budget by the grounded
# recipe: every arm starts from the FiLM snapshot (film_pt_il_64_v1.pt), takes 1,000 steps (128k pairs)
# of the shared-view pretraining with its own model, then 81,920 DAgger frames (il_*.yaml), then
# rfsg diagnose on val easy + medium. benchmarks/component_ablation.sh runs the four arms. Row 1: FGPrompt.
base: ../../pretrain/film_64_shared_view_snapshot.yaml
train:
  num_threads: 2
  run_dir: runs/ablation/pretrain_baseline
pretrain:
  steps: 1000
