#!/usr/bin/env bash
# Data-parallel training throughput: `dextrack train` on one rank and under `mpirun -n 2`, one
# thread each (env.threads 1, torch threads 1), the same experiment (32 worlds in all, horizon 32,
# PPO MLP 256-128-64, 5 mini-epochs of 1024-row minibatches), in the same run. Prints transitions
# per second (median over the iterations; the first and the last, with validation, left out), the
# split between environment and learner, and the ratio of two ranks to one. For reference, one
# process with two environment threads (the way one machine's cores are used without mpirun).
#
#   bench/bench_train_ranks.sh [DEXTRACK_BINARY] [ITERATIONS]
set -eu
dextrack=$(realpath "${1:-build/bin/dextrack}")
iterations="${2:-12}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cat > bench.yaml <<YAML
experiment: bench_ranks
references: {path: refs.h5}
generate: {seed: 11, train: 8, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 2, instances_novel: 1, val: 1}
env: {worlds: 32, threads: 1, reward: {object_rotation_weight: 1.0}}
learner: {seed: 1, options: {hidden: '256,128,64', sigma: 0.05, minibatch: 1024, threads: 1}}
train: {iterations: $iterations, horizon: 32, validation_count: 1, eval_every: 1000000, checkpoint_every: 1000000}
YAML
"$dextrack" generate bench.yaml > generate.log 2>&1 || { cat generate.log; exit 1; }
summary() {  # train.csv -> "transitions/s env_s/it learner_s/it"
  /usr/bin/python3 - "$1" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))[1:-1]
rate = statistics.median(float(r["transitions_per_s"]) for r in rows)
env = (float(rows[-1]["env_s"]) - float(rows[0]["env_s"])) / (len(rows) - 1)
learner = (float(rows[-1]["learner_s"]) - float(rows[0]["learner_s"])) / (len(rows) - 1)
print(f"{rate:.0f} {env:.3f} {learner:.3f}")
PY
}
"$dextrack" train bench.yaml run_dir=one > one.log 2>&1 || { cat one.log; exit 1; }
mpirun --oversubscribe -n 2 "$dextrack" train bench.yaml run_dir=two > two.log 2>&1 || { cat two.log; exit 1; }
"$dextrack" train bench.yaml run_dir=threads env.threads=2 > threads.log 2>&1 || { cat threads.log; exit 1; }
read -r one_rate one_env one_learner < <(summary one/train.csv)
read -r two_rate two_env two_learner < <(summary two/train.csv)
read -r threads_rate threads_env threads_learner < <(summary threads/train.csv)
printf '%-24s %14s %12s %16s\n' "" "transitions/s" "env s/it" "learner s/it"
printf '%-24s %14s %12s %16s\n' "1 rank, 1 thread" "$one_rate" "$one_env" "$one_learner"
printf '%-24s %14s %12s %16s\n' "2 ranks, 1 thread each" "$two_rate" "$two_env" "$two_learner"
printf '%-24s %14s %12s %16s\n' "1 rank, 2 env threads" "$threads_rate" "$threads_env" "$threads_learner"
/usr/bin/python3 -c "print(f'two ranks / one rank: {$two_rate / $one_rate:.2f}x; two ranks / one rank of two threads: {$two_rate / $threads_rate:.2f}x ({$iterations} iterations of 1024 transitions each)')"
