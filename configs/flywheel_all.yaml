# Flywheel stage 1 with a demonstration for every training reference (120 instead of 30): the
# same benchmark, environment, network, seed and environment steps as configs/flywheel.yaml and
# configs/ppo_baseline.yaml; only flywheel.samples differs. Does more supervision help?
#   dextrack features configs/flywheel.yaml && dextrack flywheel configs/flywheel_all.yaml
experiment: flywheel_all
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true          # the PointNet latent of each object (dextrack features)
  reward:
    object_rotation_weight: 1.0   # success needs R_err < 20 deg: reward the orientation too
track:
  tracker: sampling
  samples: 16
  horizon: 8
flywheel:
  samples: 120
  seed: 1
learner:
  seed: 1
  # sigma 0.05: the cumulative residual integrates exploration noise (0.3 rad of finger target per
  # unit action and step), a wider sigma shakes every grasp loose. c_sup 0.008: eq. 4 sums the
  # imitation term over a minibatch; with our 1024-row minibatches (the paper's GPU ones hold
  # ~16k rows) this keeps its weight per sample against the PPO terms near the paper's.
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  split: train
  iterations: 300
  horizon: 32
  # Our reward summed over 150-300 frames is on another scale than the paper's (threshold 50):
  # -50 (about -0.2 per frame) keeps the demonstrations that track the object.
  demonstration_threshold: -50
  validation_split: val
  validation_count: 16
  eval_every: 25
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
