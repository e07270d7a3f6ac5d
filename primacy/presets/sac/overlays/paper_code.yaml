# overlay=paper_code for SAC alone: the agent reset as the authors' code does it (REFERENCE.md §2c):
# Q1, Q2, their targets and the policy re-drawn, each by its own `reset_net()`; the temperature
# and the optimizers are not reset (qzj-debug/reset_mbrl model_based_rl/mbpo/trainer.py,
# MBPOTrainer.train: `self.agent.q1_network.reset_net()` ... `self.agent.policy_network.reset_net()`).
# SAC alone has no model, so the model-training items of MBPO's paper_code overlay do not apply.
reset_targets:
  agent:
    reset:
      agent_parts: networks
