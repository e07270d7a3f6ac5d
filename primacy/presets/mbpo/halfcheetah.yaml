# MBPO on HalfCheetah-v5: 200k env steps (paper Appendix B), Table 6 UTDs (model 1/250, agent 40).
# Rollout length 1 throughout (official MBPO). HalfCheetah never terminates.
total_steps: 200000
agent:
  utd: 40
rollout:
  max_length: 1
# AutoMBPO state scales (used by autombpo.controller runs only). The original gives Hopper's
# (0.01 / 100 / 10 for model holdout loss / Q-loss / policy shift); here each is Hopper's times the
# ratio of this task's median feature to Hopper's (medians 1.26 / 111 / 694 vs Hopper's 0.059 / 25 / 1.2 over the same steps),
# measured by benchmarks/autombpo_scales.py (10x MBPO, 1,000 steps after a 1,000-step warm-up).
autombpo:
  scales:
    model_loss: 0.21
    q_loss: 440.0
    policy_shift: 5700.0
