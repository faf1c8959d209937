# Robustness to noisy references (DexTrack §4.3): replay on the quickstart benchmark with the
# hand trajectory jittered at increasing levels. Other kinds: offset, penetration, outliers.
#   dextrack generate configs/quickstart.yaml && dextrack eval configs/robustness.yaml
experiment: robustness
references:
  path: runs/quickstart/benchmark.h5
env: {worlds: 16, threads: 2}
eval:
  controller: replay
  splits: [S0, S1, S2, S3]
  perturbation: jitter
  levels: [0.0, 0.005, 0.01, 0.02, 0.04]
