# overlay=paper_code: train the dynamics model the way the paper's own MBPO code does
# (x35f/unstable_baselines with its model_based_rl submodule, "USB" in REFERENCE.md §2b),
# instead of the paper's Table 7 and official MBPO (the defaults). Each item is a setting
# of its own; this file only switches them on. Sources: REFERENCE.md §2b and its code.
model:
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
