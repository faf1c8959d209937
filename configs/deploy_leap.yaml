# Deployment rehearsal on the LEAP hand: generate a small LEAP benchmark, train a generalist with
# PPO (no features: perception gives a pose, not a point cloud), then `dextrack deploy --dry-run`
# runs the 60 Hz loop against a simulated Dynamixel bus and simulated perception.
experiment: deploy_leap
plugins:
  physics: dextrack.physics.mujoco
  hand: dextrack.hand.leap
references:
  path: runs/deploy_leap/benchmark.h5
generate:
  seed: 21
  train: 60
  s0: 24
  s1: 24
  s2: 24
  s3: 24
  instances_seen: 2
  instances_novel: 1
  grasp: pinch      # thumb opposite the fingers: LEAP's palm-down sweep shoves the object 11 cm (README)
env:
  worlds: 32
  threads: 2
  action:
    finger_speed: 5   # LEAP's PD saturates 0.0095 rad from its target: 20 makes exploration bang-bang
  reward:
    object_rotation_weight: 1.0
learner:
  seed: 1
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0, minibatch: 1024}
train:
  mode: generalist
  split: train
  iterations: 800
  horizon: 32
  validation_split: val
  validation_count: 16
  eval_every: 25
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
deploy:
  robot:
    plugin: dextrack.robot.leap_dynamixel
    # port: better /dev/serial/by-id/usb-FTDI_...-if00-port0 (stable across replugging).
    # current_limit_ma: 350 for the lite hand (the default), 550 for the full hand's motors.
    # First contact: `dextrack deploy configs/deploy_leap.yaml --probe`, then `--hold 5` (README).
    options: {port: /dev/ttyUSB0, baud: '4000000', current_limit_ma: '350'}
  arm:
    plugin: dextrack.robot.simulated_arm   # the LEAP hand alone has no wrist DoF; a Franka plugin goes here
  wrist: arm
  perception:
    plugin: dextrack.perception.udp        # FoundationPose (or any estimator) publishing datagrams
    options: {port: '5005'}
  target: sim_state
  rate_hz: 60
  # One test sequence of each split. The controller this config trains (PPO alone) tracks none of
  # them to strict success (5.2 % of the test sequences: README); the dry run checks the loop, its
  # timing and that it scores what eval scores.
  sequences: [S0_0000_box_place, S1_0000_sphere_carry, S2_0000_cylinder_flip, S3_0000_shovel_flip]
