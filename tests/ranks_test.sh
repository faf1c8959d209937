#!/usr/bin/env bash
# Training and the flywheel across MPI ranks, as a user runs them under mpirun:
#  1. two ranks x 2 worlds train the run one rank x 4 worlds trains: train.csv within 1e-4 relative
#     (it prints 6 digits; float32 sums in another order move the policy by ~1e-7, which the
#     validation rollouts' contacts amplify to ~2e-5 on T_err);
#  2. the homotopy search split over two ranks finds what one rank finds, and three flywheel
#     stages with homotopy and the generator run on two ranks;
#  3. a flywheel stage on two ranks, one rank killed while mining and again while training, then
#     a rerun: the same demonstrations as an uninterrupted run, and a training log that resumed.
# Usage: ranks_test.sh DEXTRACK_BINARY SOURCE_DIR. Skipped (77) without mpirun.
set -eu
dextrack="$1"
src="$2"
command -v mpirun > /dev/null || { echo "no mpirun: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { mpirun --oversubscribe -n 2 "$@"; }

cat > ranks.yaml <<'YAML'
experiment: ranks
references: {path: refs.h5}
generate: {seed: 3, train: 4, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 2}
env: {worlds: 4, threads: 1}
learner: {options: {hidden: '32,32', minibatch: 48, mini_epochs: 2}}
train: {iterations: 3, horizon: 24, validation_count: 2, eval_every: 3}
YAML
"$dextrack" generate ranks.yaml > g.log 2>&1 || fail "generate: $(cat g.log)"

# 1. The identity: one rank with 4 worlds, two ranks with 2 each.
"$dextrack" train ranks.yaml run_dir=one > t1.log 2>&1 || fail "train on one rank: $(cat t1.log)"
mpi "$dextrack" train ranks.yaml run_dir=two > t2.log 2>&1 || fail "train on two ranks: $(cat t2.log)"
[ "$(grep -c "results in two/" t2.log)" = 1 ] || fail "two ranks should print one result: $(cat t2.log)"
/usr/bin/python3 - one/train.csv two/train.csv <<'PY' || fail "two ranks trained another run than one"
import csv, math, sys
rows = [list(csv.DictReader(open(p))) for p in sys.argv[1:3]]
assert len(rows[0]) == len(rows[1]) == 3, [len(r) for r in rows]
columns = ["transitions", "mean_reward", "episodes", "episode_reward", "policy_loss", "value_loss", "kl",
           "learning_rate", "sigma", "val_success", "val_T_err_cm", "val_reward"]
worst, where = 0.0, "-"
for a, b in zip(*rows):
    for c in columns:
        x, y = float(a[c]), float(b[c])
        if math.isnan(x) and math.isnan(y):
            continue
        gap = abs(x - y) / max(abs(x), abs(y), 1e-3)
        if gap > worst:
            worst, where = gap, f"{c} at iteration {a['iteration']}: {x} vs {y}"
        assert gap <= 1e-4, f"iteration {a['iteration']}: {c} {x} vs {y}"
print(f"two ranks = one rank: worst relative gap {worst:.2e} ({where})")
PY
# A world count the ranks do not divide is refused before anything runs.
mpi "$dextrack" train ranks.yaml run_dir=odd env.worlds=3 > t3.log 2>&1 && fail "3 worlds on 2 ranks ran"
grep -q "env.worlds: 3 worlds do not split over 2 ranks" t3.log || fail "odd worlds: $(cat t3.log)"
[ ! -e odd/config.yaml ] || fail "a refused run wrote its config"

# A command that does not split its work is refused under mpirun, once.
mpi "$dextrack" eval ranks.yaml > e2.log 2>&1 && fail "eval under mpirun ran"
[ "$(grep -c "error: dextrack eval runs in one process; under mpirun only train, flywheel, mine and homotopy" e2.log)" = 1 ] ||
  fail "eval under mpirun: $(cat e2.log)"

# The homotopy search split over two ranks finds what one rank finds (no generator: tracking only).
hom="track.tracker=sampling track.split=train track.count=4 track.samples=4 track.horizon=3 track.threads=1 homotopy.neighbours=2 homotopy.iterations=1 homotopy.generator="
"$dextrack" homotopy ranks.yaml run_dir=h1 $hom > h1.log 2>&1 || fail "homotopy on one rank: $(cat h1.log)"
mpi "$dextrack" homotopy ranks.yaml run_dir=h2 $hom > h2.log 2>&1 || fail "homotopy on two ranks: $(cat h2.log)"
/usr/bin/python3 "$src/tests/same_demonstrations.py" h1/demonstrations.h5 h2/demonstrations.h5 > /dev/null ||
  fail "two ranks' homotopy search found other results than one rank's"
cmp -s <(grep -v '^wall' h1/homotopy.txt) <(grep -v '^wall' h2/homotopy.txt) || fail "homotopy tables differ: $(cat h2/homotopy.txt)"
[ ! -e h2/homotopy_jobs ] || fail "the exchanged job files were left behind"

# Three flywheel stages with homotopy and the generator on two ranks: every collective step meets.
sed -e "s#@EXPERIMENT@#fly3#" -e "s#@REFS@#refs.h5#" -e "s#@THREADS@#1#" "$src/tests/fixtures/flywheel_three_stages.yaml" > fly3.yaml
mpi "$dextrack" flywheel fly3.yaml > f3s.log 2>&1 || fail "a 3-stage flywheel on two ranks: $(cat f3s.log)"
grep -q "^3  *2 " runs/fly3/flywheel.txt || fail "3-stage table on two ranks: $(cat runs/fly3/flywheel.txt)"
[ -s runs/fly3/stage2/generator.state ] || fail "stage 2 trained no generator on two ranks"

# 2. A flywheel stage across two ranks, killed and resumed.
cat >> ranks.yaml <<'YAML'
track: {tracker: sampling, samples: 8, horizon: 4, threads: 1}
flywheel: {stages: 1, samples: 4}
eval: {splits: [S0]}
YAML
sed -i 's/iterations: 3, horizon: 24, validation_count: 2, eval_every: 3/iterations: 40, horizon: 24, validation_count: 2, eval_every: 40, checkpoint_every: 1/' ranks.yaml
mpi "$dextrack" flywheel ranks.yaml run_dir=whole > f1.log 2>&1 || fail "flywheel on two ranks: $(cat f1.log)"
[ -s whole/demonstrations.h5 ] && [ -s whole/best.ckpt ] || fail "the flywheel stage is incomplete: $(cat f1.log)"

# Kills the rank-1 process of a flywheel under mpirun once a file matches the glob $1 (log: $2);
# mpirun then ends the whole job.
kill_rank_one_when() {
  local ready="$1" pid rank1=""
  mpi "$dextrack" flywheel ranks.yaml run_dir=cut > "$2" 2>&1 &
  pid=$!
  for _ in $(seq 1 3000); do
    if compgen -G "$ready" > /dev/null; then
      for p in $(pgrep -f "dextrack flywheel ranks.yaml run_dir=cut"); do
        tr '\0' '\n' < "/proc/$p/environ" 2> /dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && rank1=$p
      done
      [ -n "$rank1" ] && break
    fi
    sleep 0.01
  done
  [ -n "$rank1" ] || fail "never saw $ready with rank 1 running: $(cat "$2")"
  kill -9 "$rank1"
  wait "$pid" 2> /dev/null && fail "mpirun succeeded with a rank killed"
  return 0
}
kill_rank_one_when "cut/mine/tasks/*.h5" k1.log
tasks=$(ls cut/mine/tasks/*.h5 2> /dev/null | wc -l)
[ "$tasks" -lt 4 ] || fail "the killed stage mined all its tasks"
[ ! -e cut/demonstrations.h5 ] || fail "a killed stage wrote its demonstrations"
kill_rank_one_when "cut/last.ckpt" k2.log
[ "$(ls cut/mine/tasks/*.h5 | wc -l)" = 4 ] || fail "the rerun did not finish mining"
/usr/bin/python3 "$src/tests/same_demonstrations.py" whole/demonstrations.h5 cut/demonstrations.h5 > /dev/null ||
  fail "the killed and rerun stage mined other demonstrations"
done_before=$(($(wc -l < cut/train.csv) - 1))
[ "$done_before" -ge 1 ] && [ "$done_before" -lt 40 ] || fail "the killed training logged $done_before iterations"
mpi "$dextrack" flywheel ranks.yaml run_dir=cut > f3.log 2>&1 || fail "flywheel rerun: $(cat f3.log)"
grep -q "^resumed at iteration [1-9][0-9]* (last.ckpt)" f3.log || fail "training did not resume: $(cat f3.log)"
/usr/bin/python3 - cut/train.csv <<'PY' || fail "the resumed train.csv is not one log of 40 iterations"
import csv, sys
its = [int(r["iteration"]) for r in csv.DictReader(open(sys.argv[1]))]
assert its == list(range(1, 41)), its
PY
[ -s cut/best.ckpt ] && [ -s cut/metrics.json ] || fail "the rerun stage is incomplete"
echo "ranks: all checks passed"
