# Per-trajectory tracking with the sampling tracker (receding-horizon MPPI over the residual
# actions, with a control cost) on 30 of the default benchmark's training references: the share it
# solves is the supply of demonstrations the flywheel can learn from. The rollouts become
# demonstrations.
#   dextrack generate configs/benchmark.yaml      # once: writes runs/benchmark/benchmark.h5
#   dextrack track configs/track.yaml
experiment: track
references:
  path: runs/benchmark/benchmark.h5
env:
  reward:
    object_rotation_weight: 1.0   # DexTrack's optional orientation term: success needs R_err < 20 deg
track:
  tracker: sampling
  split: train
  count: 30
  samples: 16
  horizon: 8
  noise: 0.3
  temperature: 0.1
  threads: 2
