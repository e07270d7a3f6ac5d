# AutoMBPO controller training (Lai et al. 2021, the paper's Sec. 4.3 baseline): stages of
# shortened MBPO runs at 10x model UTD with the controller frozen, then PPO-clip updates.
# The original's values: 10 runs per stage, 50 epochs after a 5k warm-up (Hopper), 300
# minibatch updates of 64, Adam 3e-4, clip 0.2, epsilon 1 -> 0 over the first half.
# Cost: stages x runs shortened runs (here 100 of 55k steps on Hopper, ~55x one Hopper run).
stages: 10
runs: 10
epochs: 50
mbpo: [model.utd_mult=10]
run:
  checkpoint_every: 1
