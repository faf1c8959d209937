# DAgger: the generalist imitates the sampling planner as an online expert. Each iteration, 128
# states of the policy's own rollout, on any training reference, are labelled with the first action
# of the sampling tracker's plan from that state (track.*: 16 candidates, 8 steps); the actor learns
# from that imitation term alone (no policy gradient, no mined demonstrations). Same references,
# environment, network and transitions as configs/ppo_baseline.yaml and configs/flywheel.yaml.
#   dextrack generate configs/benchmark.yaml     # once: runs/benchmark/benchmark.h5
#   dextrack features configs/dagger.yaml        # once: the object features (PointNet latents)
#   dextrack train configs/dagger.yaml && dextrack eval configs/dagger.yaml
# A plan costs about one tracker step (25-35 ms on one core): an iteration takes ~2.2 s on two
# cores against ~0.5 s for PPO.
experiment: dagger
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 32
  threads: 2
  object_features: true
  reward:
    object_rotation_weight: 1.0
track:
  samples: 16
  horizon: 8
  threads: 2
learner:
  seed: 1
  # configs/flywheel.yaml's learner; imitation_only: the actor learns from eq. 4's term alone.
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, imitation_only: true, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4}
train:
  mode: generalist
  split: train
  iterations: 300
  horizon: 32
  dagger_labels: 128
  validation_split: val
  validation_count: 16
  eval_every: 25
eval:
  controller: policy
  splits: [S0, S1, S2, S3]
