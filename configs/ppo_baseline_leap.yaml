# The baseline of configs/flywheel_leap.yaml: the same environment, reward, observation, network,
# seed and number of environment steps, but PPO alone: no demonstrations, c_sup = 0.
#   dextrack train configs/ppo_baseline_leap.yaml && dextrack eval configs/ppo_baseline_leap.yaml
experiment: ppo_baseline_leap
plugins:
  physics: dextrack.physics.mujoco
  hand: dextrack.hand.leap
references:
  path: runs/deploy_leap/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true
  action:
    finger_speed: 5   # as configs/deploy_leap.yaml
  reward:
    object_rotation_weight: 1.0
learner:
  seed: 1
  # configs/flywheel.yaml says why each of these.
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
