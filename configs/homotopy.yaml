# Homotopy path search (DexTrack §3.3) over 30 training references of the benchmark: each is tracked
# by the sampling tracker from its own reference; for those it fails, the best results of their 3
# nearest tasks (PointNet geometry feature + trajectory summary) are transferred as baselines, for
# 3 rounds; 3 random tasks per failed one are tried too, for comparison.
# Needs runs/benchmark (dextrack generate configs/benchmark.yaml; dextrack features configs/flywheel.yaml).
experiment: homotopy
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true          # the geometry feature of the task similarity
  reward:
    object_rotation_weight: 1.0
track:
  tracker: sampling
  split: train
  count: 30
  samples: 16
  horizon: 8
homotopy:
  neighbours: 3
  iterations: 3
  random_parents: true
