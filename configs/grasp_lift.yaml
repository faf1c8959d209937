# The Allegro hand in MuJoCo grasps a 6 cm box from above and lifts it.
# Every key is documented by `dextrack schema`; unknown keys are errors.
experiment: grasp_lift
plugins:
  physics: dextrack.physics.mujoco   # swap the engine here
  hand: dextrack.hand.allegro        # swap the hand here
scene:
  timestep_s: 0.008333333333333333   # 1/120 s, DexTrack's physics step
  substeps: 2                        # 60 Hz control
  hand:
    # Palm facing down (rotation about y by 90 deg), fingers pointing along +x, above the box.
    wrist: [-0.07, 0.0, 0.16, 0.0, 1.5707963, 0.0]
  object:
    shape: box
    size: [0.03, 0.03, 0.03]
    density: 500
    position: [0.0, 0.0, 0.03]
simulate:
  script: grasp_lift
  duration_s: 3.0
  worlds: 1
  threads: 1
  grasp:
    approach_offset: [0.0, 0.0, -0.06]
    approach_s: 0.6
    close_s: 0.6
    lift_s: 1.0
    lift_height: 0.15
    close_fraction: 0.6
