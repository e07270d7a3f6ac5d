# overlay=paper_code for the probe: MBPO's overlay=paper_code, its model-training and model-reset items (the
# probe has no agent and no rollouts): the paper's own MBPO code (qzj-debug/reset_mbrl on x35f/unstable_baselines)
# instead of the paper's text and official MBPO. Each item, with its source line, is documented in
# primacy/presets/mbpo/overlays/paper_code.yaml; tests/probe/test_probe.py checks that the two agree.
model:
  utd_rule: repeat              # utd_mult early-stopped trainings back to back at each train_every event
  hidden: [200, 200, 200, 200]  # USB's 4x200 swish network
  act: swish
  score_before: true            # the holdout MSE before training is the starting best
  bootstrap: false              # one shared minibatch order, no per-member bootstrap
  shared_batches: true
  holdout_ratio: 0.1            # 10% of D_env, no cap
  holdout_cap: 0
  decay_form: full              # coefficient x sum(w^2), without the 1/2
envs:
  Humanoid-v5:
    model:
      train_every: 1000
reset_targets:
  model:
    reset:
      layers: last:1+head       # reset_layers="6,8": the last hidden layer and the head
      init: torch_default       # PyTorch's reset_parameters()
      optimizer: keep           # the Adam state left as it is
