# Tracker speed with a longer RL budget: as track_compare.yaml, but 300 PPO iterations (307 200
# transitions) per reference for the RL tracker, to see how far RL gets toward the sampling
# tracker's success and at what cost.
#   dextrack generate configs/benchmark.yaml && dextrack track configs/track_compare_long.yaml
experiment: track_compare_long
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  reward:
    object_rotation_weight: 1.0
track:
  tracker: both
  split: train
  count: 10
  samples: 16
  horizon: 8
  rl_iterations: 300
learner:
  options: {hidden: '256,128,64', sigma: 0.05, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  horizon: 32
  eval_every: 10
