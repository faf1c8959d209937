# The baseline of configs/flywheel.yaml: the same environment, reward, observation, network,
# seed and number of environment steps, but PPO alone: no demonstrations, c_sup = 0.
#   dextrack train configs/ppo_baseline.yaml && dextrack eval configs/ppo_baseline.yaml
experiment: ppo_baseline
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true          # the PointNet latent of each object (dextrack features)
  reward:
    object_rotation_weight: 1.0
learner:
  seed: 1
  # the same learner settings as configs/flywheel.yaml (see there), without supervision
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  split: train
  iterations: 300
  horizon: 32
  validation_split: val
  validation_count: 16
  eval_every: 25
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
