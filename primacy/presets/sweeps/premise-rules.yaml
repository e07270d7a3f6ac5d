description: "The premise with controls, second arm (model-only probe): the three training rules side by side on the premise's Hopper stream, at 1x and 10x, with and without the reset - MBPO's early stopping (one training every 250 / utd_mult steps), the authors' code (utd_mult early-stopped trainings back to back every 250 steps) and the fixed-compute control (100 gradient steps a training); 3 seeds"
# Fixed before the runs:
# - the stream: the premise sweep's (SAC 2x256, UTD 1, Hopper, 60k steps, return from about 100 to above 2,000;
#   the same settings, so the same transitions: the SAC run is seeded and deterministic on one machine). Every 4th
#   transition is fed (14k of its first 56k), so an early-stopped 10x run costs about 20 min on one core, not an
#   hour (stride 2 doubles D_env and the trainings); the first training at 2,500 fed (stream step 10,000, as in
#   the premise sweep), then every 250 fed (MBPO's cadence in fed steps); a reset every 3,500 fed.
# - score: a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its
#   last 28 rows (fed steps 7,250-14,000: two whole reset cycles, each from just after a reset to just before the
#   next); the curves show every row, and the last row is reported for itself.
# - test: paired over seeds (the same stream and seed in each arm): the mean difference with a Student-t 95%
#   interval, its p, and the exact sign-flip p. Comparisons, within each rule: 10x vs 1x without reset (the
#   premise), 10x with vs without reset, 1x with vs without reset. The authors' rule at 1x is MBPO's rule at 1x
#   (one training an event), so that arm is not run twice: its 1x is the early group's.
# - power: 3 seeds. The sign-flip test cannot go below p = 0.25 at n = 3; a paired t test detects 3.1 standard
#   deviations of the paired differences (80% power, 5%). The fixed-compute premise sweep measured sd 0.033 for
#   10x reset vs none: 0.10 here; these runs measure each rule's own sd.
# - the model: 5 x 3x128, as in the premise sweep (the paper's 7 x 4x200 costs about 7x more a gradient step).
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream, recorded anew: SAC (2x256, UTD 1) on Hopper for 60k steps
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # the fixed-compute control on this feed: exactly 100 gradient steps a training, no early stopping
    algo: probe
    after: [stream]
    settings: &feed {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
                     model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                     model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
                     diag.window: 1000}
    axes:
      model.utd_mult: [1, 10]
      reset.target: [none, model]
  early:          # MBPO's rule (official MBPO): each training until 5 epochs without a 1% holdout gain, best weights
    algo: probe   # kept; one training every 250 / utd_mult fed steps
    after: [stream]
    settings: {<<: *feed, model.early_stopping: true, model.max_updates: 0}
    axes:
      model.utd_mult: [1, 10]
      reset.target: [none, model]
  repeat:         # the authors' code (mbpo/trainer.py calls train_model model_utd times in a row): every 250 fed
    algo: probe   # steps, utd_mult early-stopped trainings back to back, each on a fresh holdout
    after: [stream]
    settings: {<<: *feed, model.early_stopping: true, model.max_updates: 0, model.utd_rule: repeat}
    axes:
      model.utd_mult: [10]
      reset.target: [none, model]
score_last: 28
plan:
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 7,250-14,000: two whole reset cycles)."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p; within each training rule."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5% (0.10 at the premise sweep's sd of 0.033 for the 10x reset)."
  compare:
    - ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
    - ["fixed compute, model 10× dUTD + reset", "fixed compute, model 10× dUTD"]
    - ["fixed compute, model 1× dUTD + reset", "fixed compute, model 1× dUTD"]
    - ["early stopping, model 10× dUTD", "early stopping, model 1× dUTD"]
    - ["early stopping, model 10× dUTD + reset", "early stopping, model 10× dUTD"]
    - ["early stopping, model 1× dUTD + reset", "early stopping, model 1× dUTD"]
    - ["back to back, model 10× dUTD", "early stopping, model 1× dUTD"]
    - ["back to back, model 10× dUTD + reset", "back to back, model 10× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "fixed compute, model {model.utd_mult}× dUTD{reset.target}"
  early: "early stopping, model {model.utd_mult}× dUTD{reset.target}"
  repeat: "back to back, model {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {model.utd_mult: [1, 10]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: &smoke [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
                   reset.interval=200, diag.every=100, diag.window=50]
    early: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_epochs=3,
            reset.interval=200, diag.every=100, diag.window=50]
    repeat: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_epochs=3,
             reset.interval=200, diag.every=100, diag.window=50]
