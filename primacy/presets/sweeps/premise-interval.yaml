description: "Tables 13-14 at probe scale (model-only probe): premise-rules' fixed-compute 10x group on the same Hopper stream and feed, the reset of 1, 3 or all 5 members every 3,500 fed steps, and of all members every 1,750 or 7,000; beside the no-reset arm; 3 seeds"
# Fixed before the runs:
# - why at probe scale: the paper's Tables 13-14 rank the members reset (1/3/5/7 of 7) and the interval (1e4, 2e4,
#   5e4) by MBPO's return on four tasks, 5 seeds; an MBPO run here is 15-30 min of 8k steps whose return does not
#   separate even the reset from none (the reduced comparison). The probe asks the question of the model itself: on
#   one shared stream, which reset leaves the lowest error on data it has not seen. A proxy for the paper's claim,
#   not the claim.
# - the feed and rule: premise-rules' fixed-compute group at 10x (the paper's claims are at 10x dUTD): every 4th
#   transition of the premise stream, 14k fed, a training every 25 fed steps of exactly 100 gradient steps, so every
#   arm gets the same compute; the reset re-draws the last two hidden layers. The arms with all members every 3,500
#   and without reset are premise-rules' 10x runs (the same config and the same stream: reused where finished).
# - the arms: members 1, 3, all (5) at 3,500 (the paper's 1/3/5/7 of 7 scaled to 5 members); intervals 1,750, 3,500
#   and 7,000 with all members (half, the default and twice it, as the paper's 1e4/2e4/5e4 bracket its 2e4).
# - score: a run's mean model MSE on the next 1,000 fed transitions (model_mse_new) over its last 28 rows (fed steps
#   7,250-14,000), as in premise-rules.
# - test: paired over seeds 0-2: the mean difference X - Y with a Student-t 95% interval, the t test's p and the
#   exact sign-flip p; each arm against all members every 3,500 (the paper's default), that arm against no reset.
# - power: 3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of
#   the paired differences with 80% power at 5%. The four comparisons are not corrected for multiplicity.
# - cost: 4 new arms x 3 seeds of about 10-14 min (a 10x fixed-compute run): about 2.5 core-hours.
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream (the same settings: reused from a sibling sweep, or recorded anew)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  fixed:          # premise-rules' fixed-compute 10x arms (reused): no reset, and all members every 3,500
    algo: probe
    after: [stream]
    settings: &feed {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
                     model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                     model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
                     diag.window: 1000, model.utd_mult: 10}
    axes:
      reset.target: [none, model]
  members:        # part of the ensemble reset every 3,500 fed steps (the members drawn with the seed)
    algo: probe
    after: [stream]
    settings: {<<: *feed, reset.target: model}
    axes:
      reset.members: [1, 3]
  interval:       # all members reset, every 1,750 or 7,000 fed steps
    algo: probe
    after: [stream]
    settings: {<<: *feed, reset.target: model}
    axes:
      reset.interval: [1750, 7000]
score_last: 28
plan:
  score: "a run's mean model MSE on the next 1,000 fed transitions (model_mse_new, never trained on) over its last 28 rows (fed steps 7,250-14,000)."
  test: "paired over seeds 0-2 (the same stream and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p; no correction for the four comparisons."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["10× + reset of 1 of 5 members", "10× + reset of all 5 members every 3,500"]
    - ["10× + reset of 3 of 5 members", "10× + reset of all 5 members every 3,500"]
    - ["10× + reset of all 5 members every 1,750", "10× + reset of all 5 members every 3,500"]
    - ["10× + reset of all 5 members every 7,000", "10× + reset of all 5 members every 3,500"]
    - ["10× + reset of all 5 members every 3,500", "10× no reset"]
labels:
  stream: "SAC (the recorded stream)"
  fixed: "10×{reset.target}"
  members: "10× + reset of {reset.members} of 5 members"
  interval: "10× + reset of all 5 members every {reset.interval}"
  reset.target: {none: " no reset", model: " + reset of all 5 members every 3,500"}
  reset.interval: {1750: "1,750", 7000: "7,000"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {reset.interval: [100, 200]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: &smoke [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
                   reset.interval=200, diag.every=100, diag.window=50]
    members: *smoke
    interval: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
               diag.every=100, diag.window=50]
