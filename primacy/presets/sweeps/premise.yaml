description: "The premise with controls, first arm (model-only probe): a higher model UTD with the same data, and the reset, when the UTD multiplies gradient steps exactly. A dynamics ensemble fed a shifting Hopper stream (SAC from about 100 to above 2,000 return) with a fixed budget of 100 gradient steps per training and no early stopping, at 1x and 10x, with and without the reset; 3 seeds, a pilot that sizes the next arms"
# Fixed before the runs:
# - score: a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its
#   last 28 rows (steps 14,500-28,000: two whole reset cycles, each from just after a reset to just before the
#   next, so neither one row nor the reset phase dominates); the curves show every row.
# - test: paired over seeds (the same stream and seed in each arm): the mean difference of the scores with a
#   Student-t 95% interval, the t test's p and the exact sign-flip test's p. Comparisons: 10x vs 1x without reset
#   (the premise), 10x with vs without reset (the reset at high UTD), 1x with vs without reset.
# - power: 3 seeds. The sign-flip test cannot go below p = 0.25 at n = 3 (2 / 2^3), so no result here is
#   significant by it; a paired t test detects a difference of 3.1 standard deviations of the paired
#   differences with 80% power at 5% ((t_.975,2 + t_.8,2) / sqrt(3)). This run estimates those standard
#   deviations to size the next runs (6 pairs reach p = 0.031 by sign flips).
# - why not the paper's model: 7 x 4x200 costs about 45 ms a gradient step on one core here (5 x 3x128: about
#   6 ms), and the 10x arm takes 92,000 steps a run.
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the stream: SAC (2x256, UTD 1) on Hopper for 60k steps, its D_env in order (replay.save)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # every 2nd transition of the stream fed (28k of its first 56k: SAC's climb past 2,000), a
    algo: probe   # training at 5k then every 250 / utd_mult fed steps, each exactly 100 gradient steps from the
    after: [stream]   # last weights (no early stopping, no best-epoch restore); a reset every 7k fed steps
    settings: {stream: "{sweep}/runs/stream-{task}-s0", stride: 2, total_steps: 28000, warmup_steps: 5000,
               model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
               model.early_stopping: false, model.max_updates: 100, reset.interval: 7000, diag.every: 500,
               diag.window: 1000}
    axes:
      model.utd_mult: [1, 10]
      reset.target: [none, model]
score_last: 28
plan:             # the comments above, as the report prints them (written before the runs; this key after them)
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 14,500-28,000: two whole reset cycles)."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25 (2 / 2^3); a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
    - ["fixed compute, model 10× dUTD + reset", "fixed compute, model 10× dUTD"]
    - ["fixed compute, model 1× dUTD + reset", "fixed compute, model 1× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "fixed compute, model {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {model.utd_mult: [1, 10]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
            reset.interval=200, diag.every=100, diag.window=50]
