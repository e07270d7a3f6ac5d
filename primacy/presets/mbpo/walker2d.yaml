# MBPO on Walker2d-v5: 200k env steps (paper Appendix B), Table 6 UTDs (model 1/250, agent 20).
# Rollout length 1 throughout (official MBPO). -v5 stands in for the paper's -v2.
total_steps: 200000
rollout:
  max_length: 1
