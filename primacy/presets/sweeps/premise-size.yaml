description: "The premise with controls at the paper's model size (model-only probe): premise-rules' fixed-compute group on the same Hopper stream and feed with official MBPO's 7 x 4x200 swish ensemble (5 elites) instead of 5 x 3x128; 1x and 10x, with and without the reset; 3 seeds"
# Fixed before the runs:
# - why: the premise sweeps found the no-reset model better at 10x than at 1x with a 5 x 3x128 ensemble, about 13x
#   smaller a member than the paper's; a larger model fits the same data in fewer updates and could reach, at 10x,
#   the regime where more updates on the same data make it worse. This sweep asks that with the model size alone
#   changed.
# - the model: 7 members x 4x200 with swish, 5 elites: official MBPO's network and the authors' code's (USB;
#   overlay=paper_code), the smaller of the two the issue names. The paper's Table 7 writes 4x400, about 3.5x more a
#   gradient step again (REFERENCE.md: 14-16 steps/s on one thread against 49-54 for 4x200): a 10x run would be
#   about two hours on one core.
# - the feed and rule: premise-rules' fixed-compute group unchanged (the stream: the premise sweep's, reused; every
#   4th transition, 14k fed; a training at 2,500 fed, then every 250 / utd_mult fed steps, each exactly 100 gradient
#   steps, no early stopping; a reset of the last two hidden layers of all members every 3,500 fed), so the UTD
#   multiplies gradient steps exactly and reset and no reset get the same.
# - score: a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last
#   28 rows (fed steps 7,250-14,000: two whole reset cycles); the last row is reported for itself.
# - test: paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t
#   95% interval, the t test's p and the exact sign-flip p. Comparisons as in premise-rules: 10x vs 1x without
#   reset (the premise), 10x with vs without reset, 1x with vs without reset.
# - power: 3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of
#   the paired differences with 80% power at 5%. At 5 x 3x128 the 10x - 1x gap was about 7 sd (premise sweep).
# - cost: about 45 ms a gradient step on a shared core (7x the small model's), so a 10x run (46,000 steps) is
#   about 35-45 min and a 1x run about 5; about 4.5 core-hours for the 12 runs.
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream (the same settings: reused from a sibling sweep, or recorded anew)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # premise-rules' fixed-compute group with official MBPO's ensemble
    algo: probe
    after: [stream]
    settings: {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
               model.members: 7, model.elites: 5, model.hidden: [200, 200, 200, 200], model.act: swish,
               model.precision: fp32, model.early_stopping: false, model.max_updates: 100, reset.interval: 3500,
               diag.every: 250, diag.window: 1000}
    axes:
      model.utd_mult: [1, 10]
      reset.target: [none, model]
score_last: 28
plan:
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 7,250-14,000: two whole reset cycles)."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["fixed compute 7 × 4×200, model 10× dUTD", "fixed compute 7 × 4×200, model 1× dUTD"]
    - ["fixed compute 7 × 4×200, model 10× dUTD + reset", "fixed compute 7 × 4×200, model 10× dUTD"]
    - ["fixed compute 7 × 4×200, model 1× dUTD + reset", "fixed compute 7 × 4×200, model 1× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "fixed compute 7 × 4×200, model {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {model.utd_mult: [1, 10]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32,32,32]", model.max_updates=10,
            reset.interval=200, diag.every=100, diag.window=50]
