# MBPO on Ant-v5 (27-D observation, no contact forces, as official MBPO). Not in the paper;
# settings from official MBPO: k grows 1 -> 25 over epochs 20-100; agent UTD 20.
# Budget 200k like the paper's other tasks (official MBPO ran 300k).
env: Ant-v5
total_steps: 200000
agent:
  utd: 20
rollout:
  min_epoch: 20
  max_epoch: 100
  min_length: 1
  max_length: 25
