description: "The premise with controls on a second task (model-only probe): a Walker2d stream (SAC 2x256, UTD 1, 60k steps), the fixed-compute control and MBPO's early stopping at 1x and 10x, with and without the reset, and the plasticity test on the no-reset arms; 3 seeds (Walker2d is where the paper's 10x gain is largest)"
# Fixed before the runs (the same design as premise-rules and premise-plasticity, on another task):
# - the feed: every 4th transition of the stream (14k of its first 56k); the first training at 2,500 fed, then every
#   250 fed (MBPO's cadence), a reset every 3,500 fed; the model 5 x 3x128 (as in the premise sweeps).
# - the plasticity test on the no-reset arms at fed steps 3,500, 7,000, 10,500 and 14,000 (patience 20, at most
#   20,000 gradient steps a model).
# - cost (estimated before the runs from premise-rules' and premise-plasticity's kept wall times on Hopper, AMD EPYC,
#   two single-thread runs at a time): the stream about 13 min; a run with the plasticity test 13-30 min; a
#   fixed-compute 1x run without it about 1 min and 10x about 9; an early-stopped one 5-11 and 20-40 min; about
#   6.5-7 core-hours for the 25 runs, more than one session here (a stopped sweep continues from what is committed).
seeds: [0, 1, 2]
tasks: [Walker2d-v5]
groups:
  stream:         # SAC (2x256, UTD 1) on Walker2d for 60k steps, its D_env in order
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # fixed compute: exactly 100 gradient steps a training, no early stopping; no reset, with the test
    algo: probe
    after: [stream]
    settings: &fixed {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
                      model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                      model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
                      diag.window: 1000, refit.at: [3500, 7000, 10500, 14000], refit.patience: 20,
                      refit.max_updates: 20000}
    axes:
      model.utd_mult: [1, 10]
  fixed_reset:    # the same with the reset (no test)
    algo: probe
    after: [stream]
    settings: {<<: *fixed, reset.target: model, refit.at: []}
    axes:
      model.utd_mult: [1, 10]
  early:          # MBPO's early stopping, one training every 250 / utd_mult fed steps; no reset, with the test
    algo: probe
    after: [stream]
    settings: &early {<<: *fixed, model.early_stopping: true, model.max_updates: 0}
    axes:
      model.utd_mult: [1, 10]
  early_reset:
    algo: probe
    after: [stream]
    settings: {<<: *early, reset.target: model, refit.at: []}
    axes:
      model.utd_mult: [1, 10]
score_last: 28
plan:
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 7,250-14,000: two whole reset cycles); the plasticity test: continued minus fresh of the next-window and holdout MSE at each test step and their mean."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p; within each training rule."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
    - ["fixed compute, model 10× dUTD + reset", "fixed compute, model 10× dUTD"]
    - ["fixed compute, model 1× dUTD + reset", "fixed compute, model 1× dUTD"]
    - ["early stopping, model 10× dUTD", "early stopping, model 1× dUTD"]
    - ["early stopping, model 10× dUTD + reset", "early stopping, model 10× dUTD"]
    - ["early stopping, model 1× dUTD + reset", "early stopping, model 1× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "fixed compute, model {model.utd_mult}× dUTD"
  fixed_reset: "fixed compute, model {model.utd_mult}× dUTD + reset"
  early: "early stopping, model {model.utd_mult}× dUTD"
  early_reset: "early stopping, model {model.utd_mult}× dUTD + reset"
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny]
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: &smoke [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
                   reset.interval=200, diag.every=100, diag.window=50, "refit.at=[200,400]", refit.patience=3,
                   refit.max_updates=50]
    fixed_reset: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
                  reset.interval=200, diag.every=100, diag.window=50, "refit.at=[]"]
    early: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_epochs=3,
            reset.interval=200, diag.every=100, diag.window=50, "refit.at=[200,400]", refit.patience=3,
            refit.max_updates=50]
    early_reset: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_epochs=3,
                  reset.interval=200, diag.every=100, diag.window=50, "refit.at=[]"]
