# rfsg_fusion_rollouts.yaml (the fit carried on over the fitted agent's own training-episode frames) with the
# STOP switch's own term (pretrain.fusion_switch_coef: KL between the teacher's and the student's STOP
# probabilities, rfsg.rl.fusion_fit.switch_kl). On the FiLM agent's val frames, at FiLM's rate of firing away
# from the goal's view, the fitted RFSG switch fires on 0.12 of the frames at it, FiLM's on 0.19
# (docs/results.md, "The STOP switch on the same frames"). The KL is about 0.0015 a frame at the start against
# about 2 for the other terms together, so 200 makes it about 0.3.
base: rfsg_fusion_rollouts.yaml
train:
  run_dir: runs/pretrain_rfsg_fusion_switch
pretrain:
  fusion_switch_coef: 200.0
