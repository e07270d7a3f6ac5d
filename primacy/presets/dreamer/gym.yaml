# DreamerV2 on a gymnasium task (gym/ID): obs=pixels (the env's image observations), obs=render (its rendered
# frames, e.g. gym/CartPole-v1) or obs=state (its flat vector), Discrete or Box actions (envs/gym_task.py).
# Not a setting of the paper, which runs DMC and Atari only. The world model and agent are Table 8's (as the
# DMC and Atari presets); the rest follows official DreamerV2's generic defaults where the two benchmarks
# differ: a discount head (a user's task may terminate; DMC's never do), actor_grad auto (REINFORCE for
# discrete actions, dynamics backprop for continuous), action repeat 1 (the env's own step), model UTD 1/5
# as on DMC, KL scale 1 with free nats 1 (DMC's), discount 0.99, entropy 1e-4 (DMC's; DreamerV2 Atari: 1e-3).
# Reset (reset.target=model): the paper's EMA reset of the transition predictor's hidden layer, every 2e5
# env steps = agent steps here.
action_repeat: 1
total_steps: 100000
train_every: 5
prefill: 1000
pretrain: 100
model:
  kl_free: 1.0
  kl_scale: 1.0
  discount_head: true
behaviour:
  discount: 0.99
  entropy: 1.0e-4
  actor_grad: auto
reset:
  unit: env_steps
eval:
  every: 5000
  episodes: 5
