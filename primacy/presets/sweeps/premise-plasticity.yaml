description: "The premise with controls, the plasticity test (model-only probe): at four points of the premise-rules feed, the model trained on since the start (no reset) and a freshly initialised one each train on the same D_env until early stopping, with the same holdout and minibatches, and are scored on the next window and the holdout; at 1x and 10x, under the fixed-compute rule and MBPO's early stopping; 3 seeds"
# Fixed before the runs:
# - the runs: premise-rules' no-reset arms of its fixed and early groups (the same settings; the test trains copies
#   apart from the run, so a run's rows are those of the run without it), with the test at fed steps 3,500, 7,000
#   and 10,500 (where the reset arms reset) and 14,000 (the end). Each model trains with MBPO's rule, patience 20
#   (4x MBPO's 5: to convergence, not a stopping rule's first plateau), at most 20,000 gradient steps.
# - score: per run, the mean over the four points of continued minus fresh, on the next-window MSE (what a reset
#   buys if the model has lost its plasticity: continued > fresh) and on the holdout MSE (the fit of D_env itself).
# - test: paired over seeds: the mean difference with a Student-t 95% interval, its p, and the exact sign-flip p;
#   per rule and ratio, and 10x minus 1x of that difference (the premise: the loss grows with the UTD).
# - power: 3 seeds, as in the premise sweeps: the sign-flip test cannot go below p = 0.25; a paired t test
#   detects 3.1 standard deviations of the paired differences (80% power, 5%).
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream (the same settings: reused from a sibling sweep, or recorded anew)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # premise-rules' fixed group without reset, with the test
    algo: probe
    after: [stream]
    settings: &feed {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
                     model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                     model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
                     diag.window: 1000, refit.at: [3500, 7000, 10500, 14000], refit.patience: 20,
                     refit.max_updates: 20000}
    axes:
      model.utd_mult: [1, 10]
  early:          # premise-rules' early group without reset, with the test
    algo: probe
    after: [stream]
    settings: {<<: *feed, model.early_stopping: true, model.max_updates: 0}
    axes:
      model.utd_mult: [1, 10]
score_last: 28
plan:
  score: "the plasticity test: at each test step and as the mean over the four, continued minus fresh of the next-window MSE (refit_*_mse_new) and of the holdout MSE; beside it each run's mean model MSE on the next 1,000 fed transitions over its last 28 rows, as in premise-rules."
  test: "paired over seeds 0-2: the mean difference with a Student-t 95% interval, the t test's p and the exact sign-flip p."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
    - ["early stopping, model 10× dUTD", "early stopping, model 1× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "fixed compute, model {model.utd_mult}× dUTD"
  early: "early stopping, model {model.utd_mult}× dUTD"
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
            reset.interval=200, diag.every=100, diag.window=50, "refit.at=[200,400]", refit.patience=3,
            refit.max_updates=50]
    early: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_epochs=3,
            reset.interval=200, diag.every=100, diag.window=50, "refit.at=[200,400]", refit.patience=3,
            refit.max_updates=50]
