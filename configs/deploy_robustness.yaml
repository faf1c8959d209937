# Robustness of the deployed LEAP controller (configs/deploy_leap.yaml's checkpoint) to perception:
# `dextrack deploy configs/deploy_robustness.yaml --dry-run` runs every test sequence through the
# dry-run loop at each level of position noise, latency and dropout of the simulated source (one
# kind varied at a time, the others at 0), as fast as the machine goes.
experiment: deploy_leap_robustness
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
  checkpoint: runs/deploy_leap/best.ckpt
  splits: [S0, S1, S2, S3]
deploy:
  robot:
    plugin: dextrack.robot.leap_dynamixel
  arm:
    plugin: dextrack.robot.simulated_arm
  wrist: arm
  perception:
    plugin: dextrack.perception.simulated
  target: sim_state
  realtime: false
  watchdog_s: 1.0          # as fast as it goes: a hiccup of this busy machine is not the loop missing a 60 Hz deadline
  count: 96                # every test sequence (24 a split)
  sweep_position_noise: [0, 0.005, 0.01, 0.02, 0.04]
  sweep_latency: [0, 0.033, 0.067, 0.1, 0.2]
  sweep_dropout: [0, 0.25, 0.5, 0.75, 0.9]
