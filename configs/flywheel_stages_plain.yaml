# DexTrack's data flywheel in three stages — ablation: error-weighted draws, mined from the plain references (no prior, no homotopy).
# Needs runs/benchmark (dextrack generate configs/benchmark.yaml; dextrack features configs/flywheel.yaml).
experiment: flywheel_stages_plain
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true
  reward:
    object_rotation_weight: 1.0
track:
  tracker: sampling
  samples: 16
  horizon: 8
homotopy:
  neighbours: 3
  iterations: 3
  random_parents: false
flywheel:
  stages: 3
  samples: 30
  later_samples: 15
  prior: false
  homotopy: false
  seed: 1
learner:
  seed: 1
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  split: train
  iterations: 120
  horizon: 32
  demonstration_threshold: -50
  validation_split: val
  validation_count: 16
  eval_every: 30
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
