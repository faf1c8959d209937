# Tracker speed: the RL tracker (PPO on one reference) and the sampling tracker (MPPI) side by
# side on the same 10 training references; success and wall time per reference.
#   dextrack generate configs/benchmark.yaml && dextrack track configs/track_compare.yaml
experiment: track_compare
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
  rl_iterations: 60
learner:
  options: {hidden: '256,128,64', sigma: 0.05, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  horizon: 32
  eval_every: 10
