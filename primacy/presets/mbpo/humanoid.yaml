# MBPO on Humanoid-v5 (45-D observation, as official MBPO): 200k env steps (paper Appendix B),
# model UTD 1/250 (paper Table 6; official MBPO trains every 1000 steps), agent UTD 20 (default).
# Deviation: rollouts decoupled from model training and run every 1000 steps with 5 retained
# epochs (official MBPO's Humanoid values). Coupling them to the 250-step training would need
# a 50M-transition (~22 GB) model buffer; this keeps official MBPO's 12.5M (~5.4 GB).
# Rollout schedule of official MBPO: k grows 1 -> 25 over epochs 20-300.
total_steps: 200000
rollout:
  coupled: false
  every: 1000
  retain_epochs: 5
  max_epoch: 300
  max_length: 25
