# The default synthetic benchmark: 240 sequences (120 train, 30 in each of S0-S3), then replay
# evaluated on the four test splits.
#   dextrack generate configs/benchmark.yaml && dextrack eval configs/benchmark.yaml
experiment: benchmark
plugins:
  physics: dextrack.physics.mujoco
  hand: dextrack.hand.allegro
references:
  path: runs/benchmark/benchmark.h5
generate:
  source: human     # the synthetic human hand performs the motions; its keypoints are retargeted to the hand
  seed: 1
  train: 120
  s0: 30
  s1: 30
  s2: 30
  s3: 30
  instances_seen: 3
  instances_novel: 2
  max_grasp_turn_deg: 30  # keep grasps that carry a turn: the object turns at most 30 deg in the hand when it turns 60
retarget:
  input: runs/benchmark/human.h5
env:
  worlds: 32
  threads: 2
eval:
  controller: replay
  splits: [S0, S1, S2, S3]
