# Robustness of a trained controller to noisy references (DexTrack §4.3): the flywheel's generalist
# on the benchmark's test splits with the hand trajectory jittered at increasing levels, and, with
# `--controller replay`, the open-loop baseline on the same references and noise.
#   dextrack flywheel configs/flywheel_all.yaml --seed 1         # the controller (runs/flywheel_all_seed1)
#   dextrack eval configs/robustness_policy.yaml                  # -> runs/robustness_policy/
#   dextrack eval configs/robustness_policy.yaml --controller replay  # -> runs/robustness_policy_replay/
experiment: robustness_policy
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true
  reward:
    object_rotation_weight: 1.0
eval:
  controller: policy
  checkpoint: runs/flywheel_all_seed1/best.ckpt
  splits: [S0, S1, S2, S3]
  perturbation: jitter
  levels: [0.0, 0.005, 0.01, 0.02, 0.04]
