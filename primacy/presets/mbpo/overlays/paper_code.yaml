# overlay=paper_code: train the dynamics model, and reset, the way the paper's own MBPO code does
# (x35f/unstable_baselines with its model_based_rl submodule, "USB" in REFERENCE.md §2b, and the
# authors' working fork of it, qzj-debug/reset_mbrl, §2c), instead of the paper's text, Table 7
# and official MBPO (the defaults). Each item is a setting of its own; this file only switches
# them on. Sources: REFERENCE.md §2b-2c and the code they cite.
model:
  # Model UTD as back-to-back trainings: at each train_every (250) event, utd_mult full trainings
  # in a row, each early-stopped on a fresh random holdout, then one rollout
  # (reset_mbrl model_based_rl/mbpo/trainer.py, MBPOTrainer.train:
  # `for _ in range(self.model_utd): model_log_infos = self.train_model()`, then
  # `self.rollout_model(...)`), not one training every train_every/utd_mult steps (the text).
  utd_rule: repeat
  # USB's model: 4x200 with swish (official MBPO's network), not Table 7's 4x400 ReLU.
  hidden: [200, 200, 200, 200]
  act: swish
  # Early stopping is scored before training: the holdout MSE of the current weights is the
  # starting best, so a member whose holdout never improves by more than 1% keeps its
  # pre-training weights (the default keeps at least the first epoch's update).
  score_before: true
  # One shared minibatch order for all members: USB has no per-member bootstrap.
  bootstrap: false
  shared_batches: true
  # Holdout: 10% of D_env, no cap (the default: 20%, capped at 5,000).
  holdout_ratio: 0.1
  holdout_cap: 0
  # Weight decay as USB writes it: coefficient x sum(w^2), without official MBPO's 1/2.
  decay_form: full
envs:
  # USB trains and rolls out Humanoid every 1,000 env steps (one event does both), with
  # 100k start states per event.
  Humanoid-v5:
    model:
      train_every: 1000
    rollout:
      coupled: true
      batch_per_epoch: false
reset_targets:
  # The model reset: the last hidden layer and the output layer of every member
  # (reset_mbrl mbpo/run.sh `reset_layers="6,8"`, indices into each member's
  # nn.Sequential(Linear, act, ..., Linear_out): the 4th hidden Linear and the head), re-drawn by
  # PyTorch's default `reset_parameters()` (U(+-1/sqrt(fan_in)) for weight and bias), with the Adam
  # state and the log-variance bounds left as they are (models.py reset_model touches neither).
  model:
    reset:
      layers: last:1+head
      init: torch_default
      optimizer: keep
  # The agent reset: Q1, Q2, their targets and the policy re-drawn, each by its own
  # `reset_net()`; the temperature and the optimizers are not reset
  # (reset_mbrl mbpo/trainer.py, MBPOTrainer.train: `self.agent.q1_network.reset_net()` ...
  # `self.agent.policy_network.reset_net()`, no optimizer or alpha line).
  agent:
    reset:
      agent_parts: networks
