description: "The premise with controls, the reserved buffer (Sec. 4.2, Fig. 8; model-only probe): is the reset model more accurate on the data of a near-optimal policy it never saw? A second SAC run on Hopper for 200k steps keeps its buffer; the probe's fixed-compute arms of premise-rules (1x and 10x, with and without the reset) are scored on 1,000 fixed transitions of that buffer's last 50k steps; 3 seeds"
# Fixed before the runs:
# - the reserved buffer: SAC (2x256, UTD 1) on Hopper-v5 for 200,000 steps, seed 1 (not the stream's agent),
#   its final buffer kept (replay.save). The paper keeps the whole buffer of a 1M-step SAC run, most of which a
#   near-optimal policy collected; here 200k steps cost about 45 min on one core, and their first part is random
#   and early-policy data, so the probe draws its 1,000 reserved transitions (diag.batch, fixed per seed) from
#   the last 50,000 steps only (diag.reserved_last=50000: steps 150k-200k, the run's near-optimal end).
# - the probe: premise-rules' fixed-compute group on the same stream and feed (every 4th transition, 14k fed, a
#   training every 250 / utd_mult fed steps of exactly 100 gradient steps, a reset of the last two hidden layers
#   every 3,500 fed), with the reserved buffer measured at every row. Their training and next-window error equal
#   premise-rules' runs row for row (a check of those runs); their D_env, sampled-MMSE and plasticity columns do not
#   (found after the first runs: the reserved batch's sampled MMSE draws from the diagnostics' generator, so the
#   later uniform D_env batches are other draws; the plan's score, a mean prediction on fixed transitions, is not).
# - why fixed compute only: the reset and no reset get the same gradient steps there, so a difference on the
#   reserved buffer is the reset's, not more training after it (MBPO's early stopping trains longer after a
#   reset); an early-stopping 10x run costs about 35 min, four times a fixed one.
# - score: a run's mean model MSE on the reserved transitions (model_mse_reserved) over its last 28 rows (fed
#   steps 7,250-14,000: two whole reset cycles); the curves show every row, and the last row is reported itself.
# - test: paired over seeds 0-2 (the same stream, reserved draw and seed in each arm): the mean difference with a
#   Student-t 95% interval, the t test's p and the exact sign-flip p. Comparisons: 10x with vs without reset (the
#   paper's claim, at its high UTD), 1x with vs without reset, 10x vs 1x without reset.
# - power: 3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of
#   the paired differences with 80% power at 5%.
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the premise sweep's stream (the same settings: reused from a sibling sweep, or recorded anew)
    algo: sac
    seeds: [0]
    settings: [total_steps=60000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=2000, eval.episodes=3, replay.save=true, run.checkpoint_every=5000]
  reserved:       # the near-optimal run: the stream's SAC settings, another seed, 200k steps, its buffer kept
    algo: sac
    seeds: [1]
    settings: [total_steps=200000, warmup_steps=5000, "agent.hidden=[256,256]", agent.utd=1, agent.precision=fp32,
               eval.every=5000, eval.episodes=3, replay.save=true, run.checkpoint_every=10000]
  fixed:          # premise-rules' fixed-compute group, also scored on the reserved buffer's last 50k steps
    algo: probe
    after: [stream, reserved]
    settings: {stream: "{sweep}/runs/stream-{task}-s0", stride: 4, total_steps: 14000, warmup_steps: 2500,
               model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
               model.early_stopping: false, model.max_updates: 100, reset.interval: 3500, diag.every: 250,
               diag.window: 1000, diag.reserved_buffer: "{sweep}/runs/reserved-{task}-s1",
               diag.reserved_last: 50000}
    axes:
      model.utd_mult: [1, 10]
      reset.target: [none, model]
score_last: 28
plan:
  column: model_mse_reserved
  score: "a run's mean model MSE on 1,000 fixed transitions of the reserved buffer's last 50k steps (model_mse_reserved: a second SAC run's near-optimal end, never fed) over its last 28 rows (fed steps 7,250-14,000: two whole reset cycles)."
  test: "paired over seeds 0-2 (the same stream, reserved draw and seed in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p."
  power: "3 pairs: the sign-flip test cannot go below p = 0.25; a paired t test detects 3.1 standard deviations of the paired differences with 80% power at 5%."
  compare:
    - ["fixed compute, model 10× dUTD + reset", "fixed compute, model 10× dUTD"]
    - ["fixed compute, model 1× dUTD + reset", "fixed compute, model 1× dUTD"]
    - ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
labels:
  stream: "SAC (the recorded stream)"
  reserved: "SAC, 200k steps (the reserved buffer)"
  fixed: "fixed compute, model {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {model.utd_mult: [1, 10]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    reserved: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    fixed: [stride=1, total_steps=400, warmup_steps=100, "model.hidden=[32,32]", model.max_updates=10,
            reset.interval=200, diag.every=100, diag.window=50, diag.reserved_last=300]
