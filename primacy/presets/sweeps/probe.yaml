description: "Model-only probe - the world model's primacy bias without an agent: a dynamics ensemble fed a recorded Hopper stream at model UTD 1x / 5x / 10x, with and without the world model reset, and two variants of the reset at 10x (reduced scale)"
seeds: [0, 1, 2]
tasks: [Hopper-v5]
groups:
  stream:         # the recorded stream: 5k uniform random actions, then a small SAC's own data (D_env in order)
    algo: sac
    seeds: [0]
    settings: [total_steps=21000, warmup_steps=5000, "agent.hidden=[128,128]", agent.utd=1, agent.precision=fp32,
               eval.every=1000, eval.episodes=3, replay.save=true]
  probe:          # MBPO's model training along the stream (the CI overlay's 5 x 3x128 model, 1.9x faster than 4x200
    algo: probe   # per step here); a reset every 2k of the 8k streamed SAC steps (the paper: every 2e4 of 1e5-3e5)
    after: [stream]
    settings: &probe {stream: "{sweep}/runs/stream-{task}-s0", total_steps: 13000, warmup_steps: 5000,
                      model.members: 5, model.elites: 3, model.hidden: [128, 128, 128], model.precision: fp32,
                      reset.interval: 2000, diag.every: 250, diag.window: 1000}
    axes:
      model.utd_mult: [1, 5, 10]
      reset.target: [none, model]
  variant:        # other resets at 10x (the paper's Appendix C and its DreamerV2 EMA reset): every layer of every
    algo: probe   # member re-drawn; the last two layers blended with fresh ones, new = 0.2 old + 0.8 fresh
    after: [stream]
    settings: {<<: *probe, model.utd_mult: 10, reset.target: model}   # the probe group's, at 10x with reset
    axes:
      reset.layers+reset.alpha: [[all, 1.0], [last:2, 0.8]]
labels:           # how reports name each setting
  stream: "SAC (the recorded stream)"
  probe: "model {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
  variant: "model 10× dUTD + {reset.layers+reset.alpha}"
  reset.layers+reset.alpha: {all+1.0: "reset of all layers", last:2+0.8: "EMA reset (α = 0.8)"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes: {model.utd_mult: [1, 10]}
  groups:
    stream: [total_steps=600, warmup_steps=200, eval.every=300, eval.episodes=1]
    probe: &probe_smoke [total_steps=400, warmup_steps=100, "model.hidden=[32,32]", reset.interval=200,
                         diag.every=100, diag.window=50]
    variant: *probe_smoke
