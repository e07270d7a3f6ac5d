# MBPO on Ant-v5 (27-D observation, no contact forces, as official MBPO). Not in the paper;
# official MBPO's rollout schedule: k grows 1 -> 25 over epochs 20-100 (agent UTD 20 is the default).
# Budget 200k like the paper's other tasks (official MBPO ran 300k).
total_steps: 200000
rollout:
  max_length: 25
