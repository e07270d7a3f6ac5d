# MBPO on Hopper-v5: the paper's budget (Appendix B: 130k); Table 6 UTDs (model 1/250, agent 20)
# and official MBPO's rollout schedule (k grows 1 -> 15 over epochs 20-100) are the defaults.
# Deviation from the paper: gymnasium -v5 instead of -v2 (mujoco-py is gone); returns compare roughly.
total_steps: 130000
