# A human capture, from its files to an evaluated robot reference (README: "From a capture to an
# evaluated robot reference"). Import the capture to retarget.input with one of tools/import_*.py,
# then:
#   dextrack retarget configs/capture.yaml   # human keypoints -> Allegro references (references.path)
#   dextrack eval configs/capture.yaml       # replay them in MuJoCo, with the static-object floor
# `generate` here only makes a built-in stand-in capture (the synthetic human hand, 4 sequences) to
# try the path on: `dextrack generate configs/capture.yaml`, then tools/export_capture.py.
experiment: capture
plugins:
  physics: dextrack.physics.mujoco
  hand: dextrack.hand.allegro
references:
  path: runs/capture/robot.h5
generate:
  source: human
  seed: 11
  train: 0
  s0: 1
  s1: 1
  s2: 1
  s3: 1
  instances_seen: 1
  instances_novel: 1
  val: 0
retarget:
  input: runs/capture/human.h5
env:
  worlds: 4
  threads: 2
eval:
  controller: replay
  splits: []                 # every split in the file (an import writes split "all" unless --split)
