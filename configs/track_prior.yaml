# What the tracking prior adds (DexTrack §3.2): the same 10 training references tracked by each
# per-trajectory tracker from the plain reference and on the rollout of a trained generalist (its PD
# targets become the baseline the tracker's residual is optimised on), side by side in one run.
# Needs runs/benchmark (dextrack generate configs/benchmark.yaml; dextrack features configs/flywheel.yaml)
# and the generalist of `dextrack flywheel configs/flywheel_all.yaml`.
experiment: track_prior
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true          # as the generalist was trained
  reward:
    object_rotation_weight: 1.0
track:
  tracker: both
  split: train
  count: 10
  samples: 16
  horizon: 8
  rl_iterations: 60
  prior: runs/flywheel_all_seed1/best.ckpt
learner:
  options: {hidden: '256,128,64', sigma: 0.05, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  horizon: 32
  eval_every: 10
