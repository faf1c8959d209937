# Quickstart: a small version of the default benchmark (configs/benchmark.yaml), built-in objects
# and motions, nothing to download. The synthetic human hand (21 MANO keypoints, average adult
# proportions) performs the motions on grasps that hold; retargeting turns its keypoints into
# Allegro references, as it would a capture's; then the replay controller (the reference itself
# as PD targets) is evaluated on every generalisation split. Every key is documented by
# `dextrack schema`; unknown keys are errors.
#   dextrack generate configs/quickstart.yaml   # human keypoints -> retarget.input, retargeted
#                                               # -> references.path (robot references)
#   dextrack eval configs/quickstart.yaml
# With your own human data, skip `generate`: import it (tools/import_*.py) to retarget.input, then
# `dextrack retarget configs/quickstart.yaml`.
experiment: quickstart
plugins:
  physics: dextrack.physics.mujoco   # swap the engine here
  hand: dextrack.hand.allegro        # swap the hand here: the retargeting follows
references:
  path: runs/quickstart/benchmark.h5
generate:
  source: human     # robot: the sim-checked robot grasp itself is the reference, which replay can often carry
  seed: 7
  train: 0          # the quickstart only evaluates (configs/flywheel.yaml trains)
  val: 0
  s0: 12
  s1: 12
  s2: 12
  s3: 12
  instances_seen: 2
  instances_novel: 1
  max_grasp_turn_deg: 30
retarget:
  input: runs/quickstart/human.h5
  scale: 0          # auto: the robot's wrist-to-middle-fingertip length over the human's
env:
  worlds: 16
  threads: 2
eval:
  controller: replay
  splits: [S0, S1, S2, S3]
