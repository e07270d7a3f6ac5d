# MBPO on Walker2d-v5: 200k env steps (paper Appendix B), Table 6 UTDs (model 1/250, agent 20).
# Rollout length 1 throughout (official MBPO). -v5 stands in for the paper's -v2.
env: Walker2d-v5
total_steps: 200000
agent:
  utd: 20
rollout:
  min_length: 1
  max_length: 1
