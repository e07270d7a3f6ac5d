# MBPO on Hopper-v5: the paper's budget (Appendix B: 130k) and Table 6 UTDs (model 1/250, agent 20).
# Deviations from the paper: gymnasium -v5 instead of -v2 (mujoco-py is gone); returns compare roughly.
# Rollout length schedule from official MBPO: k grows 1 -> 15 over epochs 20-100.
env: Hopper-v5
total_steps: 130000
agent:
  utd: 20
rollout:
  min_epoch: 20
  max_epoch: 100
  min_length: 1
  max_length: 15
