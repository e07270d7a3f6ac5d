description: "DMC model-UTD table (Appendix C.1) - DreamerV2 with and without reset at model UTD 1x/5x/10x of 1/5 (20 tasks); the paper's DMC table is the best over these ratios"
seeds: [0, 1, 2, 3, 4]
tasks: [dmc/acrobot-swingup, dmc/cartpole-balance, dmc/cartpole-balance_sparse, dmc/cartpole-swingup, dmc/cartpole-swingup_sparse, dmc/cheetah-run, dmc/ball_in_cup-catch, dmc/finger-spin, dmc/finger-turn_easy, dmc/finger-turn_hard, dmc/hopper-hop, dmc/hopper-stand, dmc/pendulum-swingup, dmc/quadruped-run, dmc/quadruped-walk, dmc/reacher-easy, dmc/reacher-hard, dmc/walker-run, dmc/walker-stand, dmc/walker-walk]
score_last: 1   # a run's score: its last evaluation, at the task's budget (the paper is silent; the Atari rule)
groups:
  dreamer:
    algo: dreamer
    axes:
      utd_mult: [1, 5, 10]
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  dreamer: "DreamerV2 {utd_mult}× UTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0]
  tasks: [dmc/cartpole-balance]
  settings: [overlay=tiny, reset.interval=200]
  axes:
    utd_mult: [1, 5]
