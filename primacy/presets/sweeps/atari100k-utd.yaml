description: "Atari 100k model-UTD figure (Appendix C.1) - DreamerV2 with and without reset at model UTD 1x/4x/8x of 1/16 (26 games)"
seeds: [0, 1, 2, 3, 4]
tasks: [atari/alien, atari/amidar, atari/assault, atari/asterix, atari/bank_heist, atari/battle_zone, atari/boxing, atari/breakout, atari/chopper_command, atari/crazy_climber, atari/demon_attack, atari/freeway, atari/frostbite, atari/gopher, atari/hero, atari/jamesbond, atari/kangaroo, atari/krull, atari/kung_fu_master, atari/ms_pacman, atari/pong, atari/private_eye, atari/qbert, atari/road_runner, atari/seaquest, atari/up_n_down]
score_last: 1   # a run's score: its evaluation at 100k agent steps (10 episodes), the Atari 100k protocol
groups:
  dreamer:
    algo: dreamer
    axes:
      utd_mult: [1, 4, 8]
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  dreamer: "DreamerV2 {utd_mult}× UTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0]
  tasks: [atari/pong]
  settings: [overlay=tiny, max_episode_steps=100, reset.interval=800]
  axes:
    utd_mult: [1, 8]
