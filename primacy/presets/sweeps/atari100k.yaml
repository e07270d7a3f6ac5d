description: "Atari 100k figure - DreamerV2 with and without the transition-predictor reset (26 games of Table 4, default model UTD 1/16)"
seeds: [0, 1, 2, 3, 4]
tasks: [atari/alien, atari/amidar, atari/assault, atari/asterix, atari/bank_heist, atari/battle_zone, atari/boxing, atari/breakout, atari/chopper_command, atari/crazy_climber, atari/demon_attack, atari/freeway, atari/frostbite, atari/gopher, atari/hero, atari/jamesbond, atari/kangaroo, atari/krull, atari/kung_fu_master, atari/ms_pacman, atari/pong, atari/private_eye, atari/qbert, atari/road_runner, atari/seaquest, atari/up_n_down]
score_last: 1   # a run's score: its evaluation at 100k agent steps (10 episodes), the Atari 100k protocol
groups:
  dreamer:
    algo: dreamer
    axes:
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  dreamer: "DreamerV2{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0]
  tasks: [atari/pong]
  settings: [overlay=tiny, max_episode_steps=100, reset.interval=800]   # a reset at agent step 200 of 300
