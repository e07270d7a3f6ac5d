# MBPO on HalfCheetah-v5: 200k env steps (paper Appendix B), Table 6 UTDs (model 1/250, agent 40).
# Rollout length 1 throughout (official MBPO). HalfCheetah never terminates.
total_steps: 200000
agent:
  utd: 40
rollout:
  max_length: 1
