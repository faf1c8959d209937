# Sim-to-sim with the allegro hand: generate a small benchmark (grasps found in MuJoCo), then
# replay it in MuJoCo, Bullet and ODE and compare what each engine made of it.
#   dextrack generate configs/sim2sim_allegro.yaml && dextrack sim2sim configs/sim2sim_allegro.yaml
experiment: sim2sim_allegro
plugins:
  physics: dextrack.physics.mujoco   # the engine that generates the grasps
  hand: dextrack.hand.allegro
references:
  path: runs/sim2sim_allegro/benchmark.h5
generate:
  seed: 11
  train: 0
  s0: 6
  s1: 6
  s2: 6
  s3: 6
  instances_seen: 1
  instances_novel: 1
env:
  worlds: 24
  threads: 2
eval:
  splits: [S0, S1, S2, S3]
sim2sim:
  engines: [dextrack.physics.mujoco, dextrack.physics.bullet, dextrack.physics.ode]
