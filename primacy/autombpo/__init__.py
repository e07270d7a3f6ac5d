"""AutoMBPO (Lai et al. 2021), the paper's scheduling baseline (Sec. 4.3, Fig. 15): a learned
hyper-controller that moves MBPO's real-data ratio, agent UTD and rollout length."""
