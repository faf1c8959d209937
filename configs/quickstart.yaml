# Quickstart: generate a small synthetic benchmark (built-in objects and motions, nothing to
# download), then evaluate the replay controller (the reference itself as PD targets) on every
# generalisation split. Every key is documented by `dextrack schema`; unknown keys are errors.
experiment: quickstart
plugins:
  physics: dextrack.physics.mujoco   # swap the engine here
  hand: dextrack.hand.allegro        # swap the hand here
references:
  path: runs/quickstart/benchmark.h5
generate:
  # source: human   # start from human references instead: see configs/quickstart_human.yaml
  seed: 7
  train: 0          # the quickstart only evaluates (configs/flywheel.yaml trains)
  val: 0
  s0: 12
  s1: 12
  s2: 12
  s3: 12
  instances_seen: 2
  instances_novel: 1
env:
  worlds: 16
  threads: 2
eval:
  controller: replay
  splits: [S0, S1, S2, S3]
