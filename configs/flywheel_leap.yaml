# DexTrack's flywheel, stage 1, for the LEAP hand: configs/flywheel.yaml's method and settings on the
# LEAP deployment benchmark (configs/deploy_leap.yaml's references: 60 training references, 20
# validation, 24 per test split). Its PPO baseline: configs/ppo_baseline_leap.yaml.
#   dextrack generate configs/deploy_leap.yaml        # once: runs/deploy_leap/benchmark.h5
#   dextrack features configs/flywheel_leap.yaml      # once: the object features (PointNet latents)
#   dextrack flywheel configs/flywheel_leap.yaml
experiment: flywheel_leap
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
track:
  tracker: sampling
  samples: 16
  horizon: 8
flywheel:
  samples: 30
  seed: 1
learner:
  seed: 1
  # configs/flywheel.yaml says why each of these.
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  split: train
  iterations: 300
  horizon: 32
  demonstration_threshold: -50
  validation_split: val
  validation_count: 16
  eval_every: 25
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
