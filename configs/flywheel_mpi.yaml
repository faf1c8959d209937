# One flywheel stage across MPI ranks, on built-in data: mining splits its tasks over the ranks,
# and the generalist trains data-parallel (env.worlds in all, env.worlds / R per rank, one thread
# each, so that R ranks use R cores). The same config on any number of ranks that divides
# env.worlds gives the same run (within floating-point reordering), only faster.
#   ./build/bin/dextrack generate configs/flywheel_mpi.yaml
#   ./build/bin/dextrack flywheel configs/flywheel_mpi.yaml                    # one rank
#   mpirun -n 2 ./build/bin/dextrack flywheel configs/flywheel_mpi.yaml        # two ranks
#   mpirun --hostfile hosts -n 8 ./build/bin/dextrack flywheel configs/flywheel_mpi.yaml
# (as root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1). Across machines, run_dir and
# the references must be on a file system every rank sees. A rerun resumes: mined tasks are kept
# and training continues from last.ckpt.
experiment: flywheel_mpi
references:
  path: runs/flywheel_mpi/benchmark.h5
generate:
  seed: 21
  train: 16
  val: 4
  s0: 4
  s1: 4
  s2: 0
  s3: 0
  instances_seen: 2
  instances_novel: 1
env:
  worlds: 32
  threads: 1
  reward:
    object_rotation_weight: 1.0
track:
  tracker: sampling
  samples: 16
  horizon: 8
  threads: 1
flywheel:
  samples: 8
  seed: 1
learner:
  seed: 1
  options: {hidden: '256,128,64', sigma: 0.05, c_sup: 0.008, minibatch: 1024, critic_warmup: 20, kl_target: 0.002, learning_rate: 1e-4, threads: 1}
train:
  mode: generalist
  split: train
  iterations: 60
  horizon: 32
  demonstration_threshold: -50
  validation_split: val
  validation_count: 4
  eval_every: 20
eval:
  controller: policy
  splits: [S0, S1]
