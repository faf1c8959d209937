# DexTrack's flywheel, stage 1, on the default benchmark: draw 30 training references uniformly,
# mine a demonstration for each with the sampling tracker, then train one generalist controller
# with PPO + action supervision (eq. 4) on the whole training split, and evaluate it on S0-S3.
#   dextrack generate configs/benchmark.yaml     # once: runs/benchmark/benchmark.h5
#   dextrack features configs/flywheel.yaml      # once: the object features (PointNet latents)
#   dextrack flywheel configs/flywheel.yaml      # --resume continues an interrupted run
# Its baseline with the same environment steps and seed: configs/ppo_baseline.yaml.
experiment: flywheel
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
  samples: 30
  seed: 1
learner:
  seed: 1
  # sigma 0.05: the cumulative residual integrates exploration noise (0.3 rad of finger target per
  # unit action and step), a wider sigma shakes every grasp loose. c_sup 0.008: eq. 4 sums the
  # imitation term over a minibatch; with our 1024-row minibatches (the paper's GPU ones hold
  # ~16k rows) this keeps its weight per sample against the PPO terms near the paper's.
  # critic_warmup 20, kl_target 0.002, learning_rate 1e-4: the steps measured to learn at our
  # batch sizes (the paper's KL target, 0.008, is for batches ~200x larger; README, issue 15).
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
