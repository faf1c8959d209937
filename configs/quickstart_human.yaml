# The quickstart from human references: the synthetic human hand (21 MANO keypoints, average adult
# proportions) performs the benchmark's motions on its objects; retargeting turns its keypoints
# into Allegro references; replay tracks them on every split. Nothing to download.
#   dextrack generate configs/quickstart_human.yaml   # human keypoints -> retarget.input, retargeted
#                                                     # -> references.path (robot references)
#   dextrack eval configs/quickstart_human.yaml
# With your own human data, skip `generate`: import it (tools/import_*.py) to retarget.input, then
# `dextrack retarget configs/quickstart_human.yaml`.
experiment: quickstart_human
plugins:
  physics: dextrack.physics.mujoco
  hand: dextrack.hand.allegro        # swap the hand here: the retargeting follows
references:
  path: runs/quickstart_human/benchmark.h5
generate:
  source: human
  seed: 7
  train: 0
  s0: 12
  s1: 12
  s2: 12
  s3: 12
  instances_seen: 2
  instances_novel: 1
retarget:
  input: runs/quickstart_human/human.h5
  scale: 0          # auto: the robot's wrist-to-middle-fingertip length over the human's
env:
  worlds: 16
  threads: 2
eval:
  controller: replay
  splits: [S0, S1, S2, S3]
