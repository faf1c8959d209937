# A mining stage spread over MPI ranks: 12 training references, the sampling tracker with one
# thread per rank (so that R ranks use R cores).
#   ./build/bin/dextrack mine configs/mine_mpi.yaml                                   # one rank
#   mpirun -n 2 ./build/bin/dextrack mine configs/mine_mpi.yaml                       # two ranks
# (as root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1). A rerun skips the tasks
# already in runs/mine_mpi/mine/tasks; delete that folder to mine the stage afresh.
experiment: mine_mpi
references:
  path: runs/benchmark/benchmark.h5
env:
  worlds: 1
  threads: 1
  reward:
    object_rotation_weight: 1.0
track:
  tracker: sampling
  split: train
  count: 12
  samples: 16
  horizon: 8
  threads: 1
