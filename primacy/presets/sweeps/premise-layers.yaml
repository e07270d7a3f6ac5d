description: "Table 12 at probe scale (model-only probe): premise-rules' fixed-compute 10x group on the same Hopper stream and feed, the reset of the first two, two random or all hidden layers of every member every 3,500 fed steps, beside the last two (the default) and no reset; 3 seeds"
# Fixed before the runs:
# - why at probe scale: the paper's Table 12 ranks the reset of the first two, the last two and two random hidden
#   layers by MBPO's return at 10x dUTD on four tasks; an MBPO run here is 15-30 min of 8k steps whose return does
#   not separate even the reset from none (the reduced comparison). The probe asks the question of the model: on one
#   shared stream, which layers' reset leaves the lowest error on data it has not seen. A proxy for the paper's
#   claim, not the claim. Reset of every layer is added as the full-reset control (not in Table 12).
# - the feed and rule: premise-rules' fixed-compute group at 10x (as premise-interval): every 4th transition of the
#   premise stream, 14k fed, a training every 25 fed steps of exactly 100 gradient steps, so every arm gets the same
#   compute; all 5 members reset every 3,500 fed steps. The no-reset arm and the last-two-layers arm are
#   premise-rules' 10x runs (the same config and stream: reused where finished).
# - the model has 3 hidden layers (5 x 3x128): first:2 and last:2 share the middle one; random:2 draws two of the
#   three with the seed at each reset.
# - score: a run's mean model MSE on the next 1,000 fed transitions (model_mse_new) over its last 28 rows (fed steps
#   7,250-14,000), as in premise-rules.
# - test: paired over seeds 0-2: the mean difference X - Y with a Student-t 95% interval, the t test's p and the
#   exact sign-flip p; each arm against the last two layers (the paper's choice), that arm against no reset.
# - power: 3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of
#   the paired differences with 80% power at 5%. The four comparisons are not corrected for multiplicity.
# - cost: 3 new arms x 3 seeds of about 7-10 min (a 10x fixed-compute run): about 1.3 core-hours.
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream (the same settings: reused from a sibling sweep, or recorded anew)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # premise-rules' fixed-compute 10x arms (reused): no reset, and the last two hidden layers
    algo: probe
    after: [stream]
    settings: &feed {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
                     model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                     model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
                     diag.window: 1000, model.utd_mult: 10}
    axes:
      reset.target: [none, model]
  layers:         # other hidden layers of every member reset every 3,500 fed steps
    algo: probe
    after: [stream]
    settings: {<<: *feed, reset.target: model}
    axes:
      reset.layers: ["first:2", "random:2", all]
score_last: 28
plan:
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 7,250-14,000)."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p; no correction for the four comparisons."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["10× + reset of the first two hidden layers", "10× + reset of the last two hidden layers"]
    - ["10× + reset of two random hidden layers", "10× + reset of the last two hidden layers"]
    - ["10× + reset of every layer", "10× + reset of the last two hidden layers"]
    - ["10× + reset of the last two hidden layers", "10× no reset"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "10×{reset.target}"
  layers: "10× + reset of {reset.layers}"
  reset.target: {none: " no reset", model: " + reset of the last two hidden layers"}
  reset.layers: {"first:2": "the first two hidden layers", "random:2": "two random hidden layers", all: "every layer"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: &smoke [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
                   reset.interval=200, diag.every=100, diag.window=50]
    layers: *smoke
