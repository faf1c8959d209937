# Can the demonstrations be learned from the observation at all? Mine 10 training references with
# the sampling tracker, train the generalist on them with the imitation term alone (no policy
# gradient), and evaluate its last checkpoint on the same references, beside the demonstrations.
#   dextrack track configs/imitation_check.yaml && dextrack train configs/imitation_check.yaml \
#     && dextrack eval configs/imitation_check.yaml
# Needs runs/benchmark (dextrack generate configs/benchmark.yaml). track.knots: 4 for smooth plans.
experiment: imitation_check
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  reward:
    object_rotation_weight: 1.0
track:
  tracker: sampling
  sequences: [train_0000_hammer_turn, train_0001_cylinder_carry, train_0002_cylinder_turn, train_0003_rod_turn, train_0004_sphere_place, train_0005_sphere_carry, train_0006_cylinder_place, train_0007_hammer_place, train_0008_box_chain, train_0009_cylinder_place]
  samples: 16
  horizon: 8
  knots: 0
learner:
  seed: 1
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, imitation_only: true, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  sequences: [train_0000_hammer_turn, train_0001_cylinder_carry, train_0002_cylinder_turn, train_0003_rod_turn, train_0004_sphere_place, train_0005_sphere_carry, train_0006_cylinder_place, train_0007_hammer_place, train_0008_box_chain, train_0009_cylinder_place]
  demonstrations: runs/imitation_check/demonstrations.h5
  demonstration_threshold: -1e12   # every demonstration supervises: the check is the fit
  iterations: 120
  horizon: 32
  validation_split: val
  validation_count: 8
  eval_every: 60
eval:
  controller: policy
  checkpoint: runs/imitation_check/last.ckpt
  sequences: [train_0000_hammer_turn, train_0001_cylinder_carry, train_0002_cylinder_turn, train_0003_rod_turn, train_0004_sphere_place, train_0005_sphere_carry, train_0006_cylinder_place, train_0007_hammer_place, train_0008_box_chain, train_0009_cylinder_place]
