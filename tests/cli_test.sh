#!/usr/bin/env bash
# The command line as a user runs it: plugins, validate, simulate, and bad configs that must fail
# with a named error and run nothing. Usage: cli_test.sh DEXTRACK_BINARY SOURCE_DIR
# No pipefail: the checks pipe output into grep -q, which exits at its first match; under pipefail
# the writer's SIGPIPE would then fail a check that passed (it did, under load).
set -eu
dextrack="$1"
src="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

out=$("$dextrack" plugins)
echo "$out" | grep -Eq "dextrack.physics.mujoco +physics +1\.0\.0 +1\.9 +contacts" || fail "plugins lacks mujoco: $out"
echo "$out" | grep -Eq "dextrack.learner.ppo_il +learner +1\.3\.0 +1\.9" || fail "plugins lacks ppo_il: $out"
echo "$out" | grep -Eq "dextrack.hand.allegro +hand +1.0.0 +1\.9" || fail "plugins lacks allegro: $out"
echo "$out" | grep -Eq "dextrack.robot.leap_dynamixel +robot +1\.3\.0 +1\.9 +stand_in,probe" || fail "plugins lacks the LEAP robot: $out"
echo "$out" | grep -Eq "dextrack.perception.udp +perception +1\.0\.0 +1\.9" || fail "plugins lacks the UDP perception: $out"

# Libraries that crash, abort or exit while loading: `plugins` probes each in a child and names
# it; commands load only what they name, so they run as if the libraries were not there.
crash="$(dirname "$dextrack")/../test_fixtures_crash"
if [ -d "$crash" ]; then
  out=$(DEXTRACK_PLUGIN_PATH="$crash" "$dextrack" plugins) || fail "plugins beside crashing libraries: $out"
  echo "$out" | grep -q "libcrash_segfault.so: crashed while loading: signal 11 (SIGSEGV)" || fail "segfault not named: $out"
  echo "$out" | grep -q "libcrash_exit.so: exited with status 0 while loading" || fail "exit not named: $out"
  echo "$out" | grep -q "libcrash_static_throw.so: crashed while loading: signal 6 (SIGABRT)" || fail "static throw: $out"
  echo "$out" | grep -Eq "dextrack.physics.mujoco +physics" || fail "plugins lost the good ones: $out"
  DEXTRACK_PLUGIN_PATH="$crash" "$dextrack" validate "$src/configs/quickstart.yaml" > cv.log 2>&1 ||
    fail "validate beside crashing libraries: $(cat cv.log)"
  sed 's/hand: dextrack.hand.allegro /hand: dextrack.hand.alegro /' "$src/configs/quickstart.yaml" > typo.yaml
  set +e
  DEXTRACK_PLUGIN_PATH="$crash" "$dextrack" validate typo.yaml > ct.log 2>&1
  rc=$?
  set -e
  [ "$rc" = 2 ] && grep -q "unknown hand plugin 'dextrack.hand.alegro' (found: dextrack.hand.allegro, dextrack.hand.leap" ct.log ||
    fail "a misspelt hand beside crashing libraries (rc $rc): $(cat ct.log)"
fi

valid=$("$dextrack" validate "$src/configs/quickstart.yaml")
echo "$valid" | grep -q "OK (dextrack.physics.mujoco, dextrack.hand.allegro" || fail "validate quickstart: $valid"
schema=$("$dextrack" schema)
echo "$schema" | grep -q "timestep_s:" || fail "schema"

# Bad configs: exit status 2, the file:line and key named, nothing written.
check_bad() {
  local yaml="$1" expect="$2"
  printf '%s\n' "$yaml" > bad.yaml
  set +e
  msg=$("$dextrack" simulate bad.yaml 2>&1)
  status=$?
  set -e
  [ "$status" -eq 2 ] || fail "expected exit 2 for [$yaml], got $status: $msg"
  echo "$msg" | grep -qF "$expect" || fail "expected '$expect' in: $msg"
  [ ! -e runs ] || fail "a bad config wrote a run directory"
}
check_bad "experiment: bad
scene:
  substep: 3" "bad.yaml:3:3: scene.substep: unknown key"
check_bad "experiment: bad
plugins:
  physics: dextrack.physics.nope" "bad.yaml:3:12: plugins.physics: unknown physics plugin 'dextrack.physics.nope'"
check_bad "experiment: [bad" "malformed YAML"
check_bad "experiment: bad
simulate:
  worlds: -3" "simulate.worlds: expected a non-negative integer"
check_bad "experiment: bad
eval:
  controller: demonstration" "eval.demonstrations: the demonstration controller replays a demonstrations file"
check_bad "experiment: bad
eval:
  perturbation: finger_offset" "bad.yaml:3:17: eval.perturbation: finger_offset perturbs a demonstration's targets"

# A short real run writes its results.
cat > short.yaml <<YAML
experiment: short
scene:
  hand:
    wrist: [-0.07, 0.0, 0.16, 0.0, 1.5707963, 0.0]
simulate:
  duration_s: 0.2
  worlds: 2
  threads: 2
YAML
"$dextrack" simulate short.yaml > run.log 2>&1 || fail "simulate: $(cat run.log)"
grep -q "object height" run.log || fail "no summary: $(cat run.log)"
[ -s runs/short/simulate.json ] || fail "no simulate.json"
grep -q '"worlds": 2' runs/short/simulate.json || fail "simulate.json: $(cat runs/short/simulate.json)"
[ -s runs/short/config.yaml ] || fail "no resolved config"

# key.path=value settings over the file: checked by the same schema, named by position, recorded.
"$dextrack" simulate short.yaml simulate.worlds=3 'scene.hand.finger_gains={kp: 2}' --run-dir runs/over > over.log 2>&1 \
  || fail "simulate with overrides: $(cat over.log)"
grep -q '"worlds": 3' runs/over/simulate.json || fail "override not applied: $(cat runs/over/simulate.json)"
grep -q "^# override 1: simulate.worlds=3" runs/over/config.yaml && grep -q "^# override 2: scene.hand.finger_gains=" \
  runs/over/config.yaml || fail "overrides not recorded: $(head -4 runs/over/config.yaml)"
check_usage() {  # exit status 2 and the message, nothing written
  local expect="$1"; shift
  set +e
  msg=$("$dextrack" "$@" 2>&1)
  status=$?
  set -e
  [ "$status" -eq 2 ] || fail "expected exit 2 for [$*], got $status: $msg"
  echo "$msg" | grep -qF "$expect" || fail "expected '$expect' for [$*] in: $msg"
}
check_usage "override 2: simulate.worlds: expected a non-negative integer" simulate short.yaml simulate.duration_s=0.1 simulate.worlds=-1
check_usage "override 1: simulate.wrlds: unknown key (did you mean 'worlds'?)" simulate short.yaml simulate.wrlds=2
check_usage "override 1: 'simulate.worlds': expected key.path=value" simulate short.yaml simulate.worlds
check_usage "override 1: experiment.x: experiment is a value, not a section" simulate short.yaml experiment.x=1
check_usage "unknown command 'simulat' (did you mean 'simulate'?)" simulat short.yaml
check_usage "A subcommand is required"
check_usage "not expected: --bogus" simulate short.yaml --bogus
[ ! -e runs/short_x ] || fail "a refused command wrote a run directory"
"$dextrack" --version | grep -Eq "^dextrack [0-9]+\.[0-9]+\.[0-9]+" || fail "--version: $("$dextrack" --version)"
# The learners' libtorch binds BLAS in the executable's scope: ATLAS there (Debian's Ceres config
# links it) would serve their sgemm_ instead of OpenBLAS.
if "$dextrack" --version | grep -Eq "not OpenBLAS: sgemm_ from .*(libf77blas|libatlas)"; then fail "--version: $("$dextrack" --version)"; fi
# The quickstart's stages, on a tiny benchmark: generate, then eval with replay.
cat > tiny.yaml <<YAML
experiment: tiny
references:
  path: runs/tiny/refs.h5
generate: {seed: 2, train: 0, s0: 2, s1: 1, s2: 1, s3: 1, instances_seen: 1, instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}
env: {worlds: 4, threads: 2}
YAML
"$dextrack" generate tiny.yaml > gen.log 2>&1 || fail "generate: $(cat gen.log)"
grep -q "wrote runs/tiny/refs.h5: 5 sequences" gen.log || fail "generate output: $(cat gen.log)"
# Every count at 0: refused, and the benchmark already there stays as it was.
before=$(md5sum runs/tiny/refs.h5)
check_usage "generate: every sequence count (train, val, s0..s3) is 0: nothing to write" generate tiny.yaml \
  generate.s0=0 generate.s1=0 generate.s2=0 generate.s3=0
[ "$(md5sum runs/tiny/refs.h5)" = "$before" ] || fail "a refused generate changed the benchmark"
"$dextrack" eval tiny.yaml > eval.log 2>&1 || fail "eval: $(cat eval.log)"
grep -Eq "^S0 +replay +2 " eval.log && grep -Eq "^ +floor +2 " eval.log || fail "eval table: $(cat eval.log)"
[ -s runs/tiny/metrics.json ] && [ -s runs/tiny/metrics.txt ] || fail "eval wrote no metrics"
# Runs side by side (tools/compare_runs.py): a method per name, its seeds; the floor under each split.
table=$(/usr/bin/python3 "$src/tools/compare_runs.py" "replay=runs/tiny,runs/tiny") || fail "compare_runs: $table"
echo "$table" | grep -Eq '^\| S0 \| replay \| 2 \|' && echo "$table" | grep -q '^| S0 | floor (static object) | 1 |' ||
  fail "compare_runs table: $table"
# --by-category: one row per object category, its sequences summing to the evaluated ones, per-seed counts.
table=$(/usr/bin/python3 "$src/tools/compare_runs.py" --by-category "replay=runs/tiny,runs/tiny") || fail "compare_runs --by-category: $table"
rows=$(echo "$table" | sed -n '/^| category | sequences |/,$p' | grep -E '^\| [a-z]+ \| [0-9]+ \| [0-9.]+ \[[0-9]+, [0-9]+\] / [0-9.]+ \|$')
total=$(/usr/bin/python3 -c "import json; print(len(json.load(open('runs/tiny/metrics.json'))['sequences']))")
[ -n "$rows" ] && [ "$(echo "$rows" | awk -F'|' '{n += $3} END {print n}')" -eq "$total" ] ||
  fail "compare_runs --by-category (want rows summing to $total sequences): $table"
set +e
msg=$(/usr/bin/python3 "$src/tools/compare_runs.py" "replay=runs/nothing" 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/nothing/metrics.json: missing" || fail "compare_runs on a missing run: $msg"
# A reference file with no sequences: eval refuses it and the results already there stay.
/usr/bin/python3 -c "
import h5py, shutil
shutil.copy('runs/tiny/refs.h5', 'empty.h5')
with h5py.File('empty.h5', 'a') as f:
    for k in list(f['sequences']): del f['sequences'][k]"
results_before=$(find runs/tiny -type f | sort | xargs md5sum)
check_usage "empty.h5: /: holds no sequence" eval tiny.yaml references.path=empty.h5
[ "$(find runs/tiny -type f | sort | xargs md5sum)" = "$results_before" ] || fail "eval on an empty reference file changed runs/tiny"
# A failure after the evaluation (here the report, on a damaged train.csv beside the results)
# leaves every earlier result as it was: eval's outputs are staged and committed together. What a
# killed command staged (its process is gone) is removed.
mkdir -p runs/tiny/.staging.999999999 && echo half > runs/tiny/.staging.999999999/metrics.json
printf 'iteration,transitions\n1,abc\n' > runs/tiny/train.csv
results_before=$(find runs/tiny -type f -not -path '*/.staging.*' | sort | xargs md5sum)
check_usage "runs/tiny/train.csv:2: 'abc' in column transitions is not a number" eval tiny.yaml
[ "$(find runs/tiny -type f | sort | xargs md5sum)" = "$results_before" ] || fail "a failed eval changed runs/tiny"
[ -z "$(find runs/tiny -name '.staging.*')" ] || fail "a killed command's staging stayed: $(find runs/tiny -name '.staging.*')"
rm runs/tiny/train.csv
printf 'experiment: tiny\nreferences: {path: runs/tiny/refs.h5}\neval: {splits: [S9]}\n' > badsplit.yaml
set +e
msg=$("$dextrack" eval badsplit.yaml 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "no split 'S9'" || fail "unknown split: $msg"
# validate runs every check that needs no simulation: each of these passed it before and failed later.
set +e
msg=$("$dextrack" validate badsplit.yaml 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "no split 'S9'" || fail "validate: unknown split: $msg"
msg=$("$dextrack" validate tiny.yaml 'learner.options={gama: 0.9}' 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "unknown option 'gama'" || fail "validate: learner option: $msg"
touch afile
msg=$("$dextrack" validate tiny.yaml run_dir=afile 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "afile is a file, not a run directory" || fail "validate: run_dir: $msg"
msg=$("$dextrack" validate tiny.yaml eval.controller=policy eval.checkpoint=nope.ckpt 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "nope.ckpt: no such checkpoint" || fail "validate: checkpoint: $msg"
msg=$("$dextrack" validate tiny.yaml 2>&1); status=$?
[ "$status" -eq 0 ] && echo "$msg" | grep -q "references runs/tiny/refs.h5: 5 sequences; eval takes 5" || fail "validate: $msg"
printf 'experiment: a\n---\nexperiment: b\n' > two.yaml
msg=$("$dextrack" validate two.yaml 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "two.yaml: holds 2 YAML documents" || fail "validate: two documents: $msg"
msg=$("$dextrack" validate . 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "is a directory, not a config file" || fail "validate: a directory: $msg"
set -e
# Damaged references are refused by dataset: a flipped bit (Fletcher32 checksums), a header that
# claims 2x10^9 frames in a small file (refused before allocating), another joint order.
damage() {  # damage KIND OUT: a copy of the tiny benchmark, damaged
  /usr/bin/python3 - runs/tiny/refs.h5 "$2" "$1" <<'PY'
import shutil, sys, h5py, numpy as np
src, out, kind = sys.argv[1:4]
shutil.copy(src, out)
if kind == "flip":
    with h5py.File(out, "r") as f:
        name = next(iter(f["sequences"]))
        d = f["sequences"][name]["object_pos"]
        offset, value = d.id.get_offset() if d.chunks is None else d.id.get_chunk_info(0).byte_offset, d[()]
    data = bytearray(open(out, "rb").read())
    data[offset + 8 * 5] ^= 0x01  # the low mantissa bit of one coordinate: a silent change without a checksum
    open(out, "wb").write(bytes(data))
elif kind == "huge":
    with h5py.File(out, "r+") as f:
        g = f["sequences"][next(iter(f["sequences"]))]
        del g["hand_qpos"]
        g.create_dataset("hand_qpos", shape=(2_000_000_000, 22), chunks=(1000, 22), dtype="f8")
elif kind == "order":
    with h5py.File(out, "r+") as f:
        names = list(f.attrs["dof_names"])
        names[6], names[7] = names[7], names[6]
        f.attrs["dof_names"] = np.array(names, dtype=f.attrs["dof_names"].dtype)
PY
}
set +e
for kind in flip huge order; do
  damage "$kind" "runs/tiny/$kind.h5" || fail "damage $kind"
  msg=$("$dextrack" eval tiny.yaml references.path="runs/tiny/$kind.h5" run_dir=runs/damaged 2>&1); status=$?
  case "$kind" in
    flip) want="object_pos: its checksum (Fletcher32) does not match" ;;
    huge) want="hand_qpos: claims 44000000000 values but the file stores 0 bytes" ;;
    order) want="dof_names\[6\] is " ;;
  esac
  [ "$status" -ne 0 ] && echo "$msg" | grep -q "$want" || fail "damaged references ($kind): $status $msg"
  [ ! -e runs/damaged ] || fail "a refused eval ($kind) wrote runs/damaged"
done
set -e
# sim2sim over the tiny benchmark in two engines.
printf 'experiment: tiny\nreferences: {path: runs/tiny/refs.h5}\nenv: {worlds: 4, threads: 2}\nsim2sim: {engines: [dextrack.physics.mujoco, dextrack.physics.ode]}\n' > s2s.yaml
"$dextrack" sim2sim s2s.yaml > s2s.log 2>&1 || fail "sim2sim: $(cat s2s.log)"
grep -q "dextrack.physics.mujoco vs dextrack.physics.ode" s2s.log || fail "sim2sim table: $(cat s2s.log)"
grep -q '"divergence"' runs/tiny/sim2sim.json || fail "sim2sim.json"
# track: the sampling tracker on one reference, into a demonstration file.
printf 'experiment: tiny\nreferences: {path: runs/tiny/refs.h5}\ntrack: {split: S0, count: 1, samples: 4, horizon: 3}\n' > track.yaml
"$dextrack" track track.yaml > track.log 2>&1 || fail "track: $(cat track.log)"
grep -q "demonstrations in runs/tiny/demonstrations.h5" track.log || fail "track output: $(cat track.log)"
[ -s runs/tiny/demonstrations.h5 ] || fail "no demonstration file"
# Each row keeps its own sequence's floor and replay columns whatever the order of track.sequences
# (eval lists sequences by name).
read -r first second <<<"$(/usr/bin/python3 -c "import h5py; print(*sorted(h5py.File('runs/tiny/refs.h5', 'r')['sequences'])[:2])")"
"$dextrack" track track.yaml "track.sequences=[$second]" run_dir=runs/track_one > t1.log 2>&1 || fail "track one: $(cat t1.log)"
"$dextrack" track track.yaml "track.sequences=[$second, $first]" run_dir=runs/track_two > t2.log 2>&1 || fail "track two: $(cat t2.log)"
row() { grep "^$2 " "$1" | awk '{print $2, $3, $4, $5, $6, $7}'; }
[ -n "$(row t1.log "$second")" ] && [ "$(row t1.log "$second")" = "$(row t2.log "$second")" ] ||
  fail "track: $second's floor and replay columns moved with the order: $(row t1.log "$second") / $(row t2.log "$second")"
# Learning, tiny: object features, train (+ resume), eval of the checkpoint, the flywheel, the RL
# tracker beside the sampling one; a bad learner option and a damaged checkpoint are refused.
cat > learn.yaml <<YAML
experiment: learn
references: {path: runs/tiny/refs.h5}
env: {worlds: 2, threads: 2, object_features: true}
features: {points: 32, latent_dim: 8, steps: 20, resample_every: 10}
learner: {options: {hidden: '16', minibatch: 16, mini_epochs: 1, threads: 1}}
train: {split: S0, iterations: 2, horizon: 4, validation_split: S1, validation_count: 1, eval_every: 1,
        demonstration_threshold: -1000000}
track: {split: S0, count: 1, samples: 4, horizon: 2, tracker: sampling, rl_iterations: 2}
flywheel: {samples: 1}
eval: {controller: policy, splits: [S1]}
YAML
"$dextrack" train learn.yaml > tr.log 2>&1 && fail "train without features should fail: $(cat tr.log)"
grep -q "no such object features file (run \`dextrack features CONFIG\`)" tr.log || fail "features missing: $(cat tr.log)"
"$dextrack" features learn.yaml > ft.log 2>&1 || fail "features: $(cat ft.log)"
grep -q "encoded .* objects (8-d latent, 32 points each)" ft.log || fail "features output: $(cat ft.log)"
[ -s runs/tiny/refs.features.h5 ] && [ -s runs/tiny/refs.features.h5.encoder.ckpt ] || fail "no features file"
"$dextrack" train learn.yaml > tr.log 2>&1 || fail "train: $(cat tr.log)"
grep -q "trained 2 iterations, 16 transitions" tr.log || fail "train output: $(cat tr.log)"
[ "$(wc -l < runs/learn/train.csv)" -eq 3 ] || fail "train.csv: $(cat runs/learn/train.csv)"
sed -i 's/iterations: 2,/iterations: 3,/' learn.yaml
"$dextrack" train learn.yaml --resume > tr.log 2>&1 || fail "resume: $(cat tr.log)"
grep -q "trained 3 iterations, 24 transitions" tr.log || fail "resume output: $(cat tr.log)"
[ "$(wc -l < runs/learn/train.csv)" -eq 4 ] || fail "resumed train.csv: $(cat runs/learn/train.csv)"
# Resuming under other settings than the ones that made the checkpoint is refused, by key, writing nothing.
config_before=$(md5sum runs/learn/config.yaml)
set +e
msg=$("$dextrack" train learn.yaml --resume "learner.options={hidden: '32', minibatch: 16, mini_epochs: 1, threads: 1}" 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "train --resume would resume a run made with other settings:" &&
  echo "$msg" | grep -q "learner.options.hidden: 16 -> 32" || fail "resume under other settings: $msg"
[ "$(md5sum runs/learn/config.yaml)" = "$config_before" ] || fail "a refused resume rewrote runs/learn/config.yaml"
"$dextrack" eval learn.yaml > ev.log 2>&1 || fail "eval policy: $(cat ev.log)"
grep -q "controller: policy best.ckpt" ev.log || fail "eval policy output: $(cat ev.log)"
"$dextrack" flywheel learn.yaml > fw.log 2>&1 || fail "flywheel: $(cat fw.log)"
grep -q "mined 1 demonstrations with the sampling tracker" fw.log || fail "flywheel output: $(cat fw.log)"
set +e
msg=$("$dextrack" flywheel learn.yaml track.samples=8 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "flywheel would resume a run made with other settings:" &&
  echo "$msg" | grep -q "track.samples: 4 -> 8" || fail "flywheel rerun under other settings: $msg"
# A one-stage flywheel's rerun may train longer (nothing is built on its controller): training
# continues from last.ckpt, the mining is kept.
"$dextrack" flywheel learn.yaml train.iterations=4 > fw.log 2>&1 || fail "flywheel trained longer: $(cat fw.log)"
grep -q "trained 4 iterations, 32 transitions (1 iterations in this run)" fw.log || fail "flywheel trained longer: $(cat fw.log)"
# New objects for the trained policy: encoded by the trained encoder, no training; then evaluated.
sed -e 's#runs/tiny/refs.h5#runs/novel/refs.h5#' -e 's/seed: 2,/seed: 9,/' tiny.yaml > novel.yaml
"$dextrack" generate novel.yaml > ng.log 2>&1 || fail "generate new objects: $(cat ng.log)"
sed -e 's#runs/tiny/refs.h5#runs/novel/refs.h5#' -e 's/^experiment: learn/experiment: learn_novel/' learn.yaml > novel_learn.yaml
printf 'eval: {controller: policy, checkpoint: runs/learn/best.ckpt, splits: [S1]}\n' >> novel_learn.yaml
sed -i '/^eval: {controller: policy, splits: \[S1\]}$/d' novel_learn.yaml
"$dextrack" features novel_learn.yaml --encoder runs/tiny/refs.features.h5.encoder.ckpt > nf.log 2>&1 || fail "features --encoder: $(cat nf.log)"
grep -q "encoded .* objects (with runs/tiny/refs.features.h5.encoder.ckpt)" nf.log && [ -s runs/novel/refs.features.h5 ] || fail "features --encoder output: $(cat nf.log)"
[ ! -e runs/novel/refs.features.h5.encoder.ckpt ] || fail "features --encoder wrote a new encoder"
"$dextrack" eval novel_learn.yaml > ne.log 2>&1 || fail "eval on new objects: $(cat ne.log)"
set +e
msg=$("$dextrack" features novel_learn.yaml --encoder runs/learn/best.ckpt 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "best.ckpt: not an encoder checkpoint" || fail "features --encoder with a policy checkpoint: $msg"
sed -i 's/tracker: sampling/tracker: both/' learn.yaml
"$dextrack" track learn.yaml > tk.log 2>&1 || fail "track both: $(cat tk.log)"
grep -q "^rl: *succeeded on" tk.log && [ -s runs/learn/demonstrations_rl.h5 ] || fail "rl tracker: $(cat tk.log)"
head -c 3000 runs/learn/best.ckpt > runs/learn/cut.ckpt
printf 'experiment: learn\nreferences: {path: runs/tiny/refs.h5}\neval: {controller: policy, checkpoint: runs/learn/cut.ckpt}\n' > cut.yaml
set +e
msg=$("$dextrack" eval cut.yaml 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "checkpoint runs/learn/cut.ckpt: truncated" || fail "cut checkpoint: $msg"
printf 'experiment: learn\nreferences: {path: runs/tiny/refs.h5}\nlearner: {options: {gama: 0.9}}\ntrain: {split: S0, validation_split: S1}\n' > opt.yaml
config_before=$(md5sum runs/learn/config.yaml)
msg=$("$dextrack" train opt.yaml 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "learner.options: .*unknown option 'gama'" || fail "bad option: $msg"
[ "$(md5sum runs/learn/config.yaml)" = "$config_before" ] || fail "a refused train rewrote runs/learn/config.yaml"
cp runs/learn/last.ckpt last.bak && cp runs/learn/cut.ckpt runs/learn/last.ckpt
msg=$("$dextrack" train learn.yaml --resume train.iterations=9 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "last.ckpt: truncated" || fail "resume from a cut checkpoint: $msg"
[ "$(md5sum runs/learn/config.yaml)" = "$config_before" ] || fail "a refused resume rewrote runs/learn/config.yaml"
cp last.bak runs/learn/last.ckpt
set -e
# Human keypoints -> import -> retarget -> robot references -> eval (Debian's python3: numpy, h5py).
py=/usr/bin/python3
$py "$src/tests/make_hand_keypoints.py" hand.npy
$py "$src/tools/import_keypoints.py" hand.npy human.h5 --object box:0.03,0.03,0.03 --split S0 > imp.log 2>&1 || fail "import: $(cat imp.log)"
set +e
msg=$($py "$src/tools/import_keypoints.py" hand.npy bad.h5 --object cone:1 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "expected one of sphere, box, capsule, cylinder, mesh:PATH.obj or none, got 'cone'" || fail "bad object: $msg"
$py -c "import numpy as np; np.savez('k.npz', other=np.zeros((4, 21, 3)))"
msg=$($py "$src/tools/import_keypoints.py" k.npz bad.h5 --object box:0.03,0.03,0.03 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "no array 'keypoints' (it has: other)" || fail "missing key: $msg"
$py -c "import numpy as np; np.save('w.npy', np.zeros((4, 20, 3)))"
msg=$($py "$src/tools/import_keypoints.py" w.npy bad.h5 --object box:0.03,0.03,0.03 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "expected shape (T, 21, 3), got (4, 20, 3)" || fail "wrong shape: $msg"
set -e
[ ! -e bad.h5 ] || fail "a refused import wrote a file"
printf 'experiment: human\nreferences: {path: runs/human/robot.h5}\nretarget: {input: human.h5}\nenv: {worlds: 2}\n' > human.yaml
"$dextrack" retarget human.yaml > rt.log 2>&1 || fail "retarget: $(cat rt.log)"
grep -q "wrote runs/human/robot.h5: 1 robot references" rt.log || fail "retarget output: $(cat rt.log)"
"$dextrack" eval human.yaml > he.log 2>&1 || fail "eval of retargeted: $(cat he.log)"
# GRAB layout: a random MANO-layout model and a GRAB-layout sequence, written by the test itself.
mkdir grab
$py "$src/tests/make_grab_fixture.py" grab
$py "$src/tools/import_grab.py" grab/cube_lift_1.npz grab.h5 --mano grab/MANO_RIGHT.pkl --object box:0.03,0.03,0.03 \
  --split S0 > grab.log 2>&1 || fail "import_grab: $(cat grab.log)"
grep -q "sequence 'cube_lift_1' (10 frames" grab.log || fail "import_grab output: $(cat grab.log)"
set +e
msg=$($py "$src/tools/import_grab.py" grab/bad_shape.npz g2.h5 --mano grab/MANO_RIGHT.pkl --object box:0.03,0.03,0.03 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "params.hand_pose: expected shape (20, 24), got (20, 10)" || fail "grab shape: $msg"
msg=$($py "$src/tools/import_grab.py" grab/no_object.npz g2.h5 --mano grab/MANO_RIGHT.pkl --object box:0.03,0.03,0.03 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "missing key 'object'" || fail "grab key: $msg"
msg=$($py "$src/tools/import_grab.py" grab/cube_lift_1.npz g2.h5 --mano grab/not_mano.pkl --object box:0.03,0.03,0.03 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "not a MANO model: missing key(s) shapedirs" || fail "grab mano: $msg"
set -e
[ ! -e g2.h5 ] || fail "a refused GRAB import wrote a file"
printf 'experiment: grab\nreferences: {path: runs/grab/robot.h5}\nretarget: {input: grab.h5}\n' > grab.yaml
"$dextrack" retarget grab.yaml > grt.log 2>&1 || fail "retarget grab: $(cat grt.log)"
# TACO layout: torch-tensor pickles, (N, 4, 4) object poses, a centimetre mesh; written by the test.
mkdir taco
$py "$src/tests/make_taco_fixture.py" taco
$py "$src/tools/import_taco.py" taco "(lift, cube, table)" 20231104_001 taco.h5 --mano taco/MANO_RIGHT.pkl \
  --split S0 > taco.log 2>&1 || fail "import_taco: $(cat taco.log)"
grep -q "sequence 'taco_20231104_001' (29 frames, object taco_007)" taco.log || fail "import_taco output: $(cat taco.log)"
set +e
msg=$($py "$src/tools/import_taco.py" taco "(lift, cube, table)" bad_shape t2.h5 --mano taco/MANO_RIGHT.pkl 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "frame 00000: hand_pose: expected 48 values, got shape (45,)" || fail "taco shape: $msg"
msg=$($py "$src/tools/import_taco.py" taco "(lift, cube, table)" no_trans t2.h5 --mano taco/MANO_RIGHT.pkl 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "frame 00000: missing key 'hand_trans'" || fail "taco key: $msg"
msg=$($py "$src/tools/import_taco.py" taco "(lift, cube, table)" short_object t2.h5 --mano taco/MANO_RIGHT.pkl 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "tool_007.npy: expected shape (15, 4, 4)" || fail "taco object: $msg"
msg=$($py "$src/tools/import_taco.py" taco "(lift, cube, table)" 20231104_001 t2.h5 --mano grab/not_mano.pkl 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "not a MANO model: missing key(s) shapedirs" || fail "taco mano: $msg"
set -e
[ ! -e t2.h5 ] || fail "a refused TACO import wrote a file"
printf 'experiment: taco\nreferences: {path: runs/taco/robot.h5}\nretarget: {input: taco.h5}\n' > taco.yaml
"$dextrack" retarget taco.yaml > trt.log 2>&1 || fail "retarget taco (mesh object): $(cat trt.log)"
grep -q "wrote runs/taco/robot.h5: 1 robot references" trt.log || fail "retarget taco output: $(cat trt.log)"
# The synthetic human source -> retarget (auto scale) -> eval: the quickstart's human path, small.
printf 'experiment: synth\nreferences: {path: runs/synth/robot.h5}\nretarget: {input: runs/synth/human.h5, scale: 0}\ngenerate: {source: human, seed: 3, train: 0, s0: 1, s1: 0, s2: 1, s3: 0, instances_seen: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\nenv: {worlds: 2}\n' > synth.yaml
"$dextrack" generate synth.yaml > sg.log 2>&1 || fail "generate human: $(cat sg.log)"
grep -q "wrote runs/synth/human.h5: 2 human sequences" sg.log || fail "generate human output: $(cat sg.log)"
grep -q "wrote runs/synth/robot.h5: 2 robot references" sg.log || fail "generate human retargets: $(cat sg.log)"
"$dextrack" retarget synth.yaml > sr.log 2>&1 || fail "retarget synthetic human: $(cat sr.log)"
grep -q "frames/s on one core" sr.log || fail "retarget summary: $(cat sr.log)"
head -1 runs/synth/retarget_residuals.csv | grep -q "^sequence,frame,wrist_mm,.*,penetration_mm$" || fail "residuals csv"
rows=$(wc -l < runs/synth/retarget_residuals.csv); [ "$rows" -ge 201 ] && [ "$rows" -le 481 ] || fail "residuals csv rows (2 sequences of 100-240 frames + header): $rows"
"$dextrack" eval synth.yaml > se.log 2>&1 || fail "eval of the retargeted synthetic human: $(cat se.log)"
# Deployment: a dry run of the replay controller on a tiny LEAP benchmark, in real time at 60 Hz.
# The watchdog at 0.5 s, not 50 ms: ctest runs two tests at once, and a cycle that a loaded machine
# delayed (63 ms measured beside other work) would stop the run in its safe state; the watchdog's
# own behaviour is tests/test_deploy.cpp's.
printf 'experiment: dep\nplugins: {hand: dextrack.hand.leap}\nreferences: {path: runs/dep/refs.h5}\ngenerate: {seed: 4, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\nenv: {worlds: 1}\neval: {controller: replay}\ndeploy: {arm: {plugin: dextrack.robot.simulated_arm}, count: 1, watchdog_s: 0.5}\n' > dep.yaml
"$dextrack" generate dep.yaml > dg.log 2>&1 || fail "generate LEAP: $(cat dg.log)"
"$dextrack" deploy dep.yaml --dry-run > dd.log 2>&1 || fail "deploy --dry-run: $(cat dd.log)"
grep -q "deploy log replayed in simulation" dd.log || fail "deploy output: $(cat dd.log)"
frames=$(/usr/bin/python3 -c "import h5py; s = h5py.File('runs/dep/refs.h5')['sequences']; print(next(iter(s.values()))['hand_qpos'].shape[0])")
# One log row per cycle; every frame has its cycle unless the object fell (then, as in eval, the sequence ends).
expected=$(/usr/bin/python3 -c "import json; s = json.load(open('runs/dep_deploy/deploy.json'))['sequences'][0]; print(s['cycles'] + 1 if s['outcome'] != 'completed' else $frames)")
[ "$(wc -l < runs/dep_deploy/cycles/S0_0000*.csv)" -eq "$expected" ] || fail "deploy cycle log rows: $(wc -l < runs/dep_deploy/cycles/S0_0000*.csv), expected $expected (the reference has $frames frames)"
grep -q "round trip" dd.log || fail "deploy printed no bring-up: $(cat dd.log)"
# The first contact with a hand: probe (writes and moves nothing), hold, and a slow adapter refused.
"$dextrack" deploy dep.yaml --dry-run --probe > dp.log 2>&1 || fail "deploy --probe: $(cat dp.log)"
grep -q "probe: all 16 joints answer" dp.log && grep -q "probe wrote nothing" dp.log || fail "probe output: $(cat dp.log)"
"$dextrack" deploy dep.yaml --dry-run --hold 0.5 > dho.log 2>&1 || fail "deploy --hold: $(cat dho.log)"
grep -q "^held [0-9]* cycles" dho.log || fail "hold output: $(cat dho.log)"
"$dextrack" deploy dep.yaml --dry-run --hold 0.5 deploy.robot.options.stand_in_latency_ms=16 > dsl.log 2>&1 && fail "an adapter with 16 ms latency was accepted"
grep -q "latency timer" dsl.log || fail "slow adapter: $(cat dsl.log)"
for f in deploy.json deploy.txt rollouts.h5 viewer.html report.html; do [ -s "runs/dep_deploy/$f" ] || fail "deploy wrote no $f"; done
# Without a dry run: simulated perception is refused, and the configured device must exist.
"$dextrack" deploy dep.yaml > dr.log 2>&1 && fail "deploy with simulated perception succeeded"
grep -q "dep.yaml: deploy.perception: dextrack.perception.simulated needs the true object pose" dr.log || fail "deploy perception: $(cat dr.log)"
sed "s#deploy: {#deploy: {robot: {plugin: dextrack.robot.leap_dynamixel, options: {port: $work/ttyUSB7}}, perception: {plugin: dextrack.perception.udp, options: {port: '47999'}}, #" dep.yaml > hw.yaml
"$dextrack" deploy hw.yaml > dh.log 2>&1 && fail "deploy on a missing serial port succeeded"
grep -q "dextrack.robot.leap_dynamixel: configure: $work/ttyUSB7: cannot open" dh.log || fail "deploy without hardware: $(cat dh.log)"
"$dextrack" deploy hw.yaml --probe > dph.log 2>&1 && fail "probe on a missing serial port succeeded"
grep -q "probe: $work/ttyUSB7: cannot open" dph.log || fail "probe without hardware: $(cat dph.log)"
# An 'arm' wrist needs an arm.
sed 's/deploy: {arm: {plugin: dextrack.robot.simulated_arm}, count: 1, watchdog_s: 0.5}/deploy: {count: 1, watchdog_s: 0.5}/' dep.yaml > noarm.yaml
"$dextrack" deploy noarm.yaml --dry-run > dn.log 2>&1 && fail "deploy without an arm succeeded"
grep -q "noarm.yaml: deploy.wrist: 'arm', but dextrack.robot.leap_dynamixel has no wrist DoF" dn.log || fail "no-arm error: $(cat dn.log)"
# Mining stages: one rank, two MPI ranks (the same demonstrations), and a killed run resumed.
printf 'experiment: mine\nreferences: {path: runs/mine/refs.h5}\ngenerate: {seed: 6, train: 6, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 1}\nenv: {worlds: 1}\ntrack: {tracker: sampling, split: train, count: 6, samples: 8, horizon: 4, threads: 1}\n' > mine.yaml
"$dextrack" generate mine.yaml > mg.log 2>&1 || fail "generate for mining: $(cat mg.log)"
"$dextrack" mine mine.yaml > m1.log 2>&1 || fail "mine: $(cat m1.log)"
grep -q "stage: 6 tasks" m1.log || fail "mine output: $(cat m1.log)"
cp runs/mine/demonstrations.h5 one_rank.h5
rm -rf runs/mine/mine runs/mine/demonstrations.h5
if command -v mpirun > /dev/null; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -n 2 "$dextrack" mine mine.yaml > m2.log 2>&1 ||
    fail "mpirun -n 2 mine: $(cat m2.log)"
  grep -q "rank 1/2: 3 tasks to mine" m2.log || fail "mine ranks: $(cat m2.log)"
  /usr/bin/python3 "$src/tests/same_demonstrations.py" one_rank.h5 runs/mine/demonstrations.h5 > /dev/null ||
    fail "two ranks mined other demonstrations than one"
  rm -rf runs/mine/mine runs/mine/demonstrations.h5
fi
"$dextrack" mine mine.yaml > mk.log 2>&1 &
pid=$!
for _ in $(seq 1 1000); do [ -n "$(ls runs/mine/mine/tasks/*.h5 2> /dev/null)" ] && break; sleep 0.01; done
kill -9 "$pid"; wait "$pid" 2> /dev/null || true
finished=$(ls runs/mine/mine/tasks/*.h5 | wc -l)
[ "$finished" -ge 1 ] && [ "$finished" -lt 6 ] || fail "the killed mining run finished $finished tasks"
[ ! -e runs/mine/demonstrations.h5 ] || fail "a killed stage merged its demonstrations"
"$dextrack" mine mine.yaml > mr.log 2>&1 || fail "mine resume: $(cat mr.log)"
grep -q "rank 0/1: $((6 - finished)) tasks to mine, $finished already mined" mr.log || fail "mine resume skipped: $(cat mr.log)"
/usr/bin/python3 "$src/tests/same_demonstrations.py" one_rank.h5 runs/mine/demonstrations.h5 > /dev/null ||
  fail "the resumed stage mined other demonstrations"
# Homotopy search with the generator, on the same small stage.
printf 'homotopy: {neighbours: 2, iterations: 2, generator_steps: 100, generator_options: {hidden: "32", diffusion_steps: "20", batch: "64"}}\n' >> mine.yaml
"$dextrack" homotopy mine.yaml > mh.log 2>&1 || fail "homotopy: $(cat mh.log)"
grep -q "6 tasks: the plain sampling tracker solves" mh.log || fail "homotopy output: $(cat mh.log)"
grep -q "effective parents (first round, plain results transferred): nearest [0-9]*/[0-9]* (.*), random .*, generator-proposed" mh.log ||
  fail "homotopy shares: $(cat mh.log)"
[ -s runs/mine/homotopy.json ] || fail "homotopy wrote no homotopy.json"
# The three-stage flywheel on the same small stage: runs, and a rerun resumes to the same table.
sed -e "s#@EXPERIMENT@#fly#" -e "s#@REFS@#runs/mine/refs.h5#" -e "s#@THREADS@#2#" "$src/tests/fixtures/flywheel_three_stages.yaml" > fly.yaml
"$dextrack" flywheel fly.yaml > f1.log 2>&1 || fail "staged flywheel: $(cat f1.log)"
grep -q "^3  *2 " runs/fly/flywheel.txt || fail "staged flywheel table: $(cat runs/fly/flywheel.txt)"
for k in 1 2 3; do [ -s runs/fly/stage$k/best.ckpt ] && [ -s runs/fly/stage$k/metrics.json ] || fail "stage $k incomplete"; done
[ -s runs/fly/stage2/generator.state ] || fail "stage 2 trained no generator"
cp runs/fly/flywheel.txt fly_first.txt
"$dextrack" flywheel fly.yaml > f2.log 2>&1 || fail "staged flywheel rerun: $(cat f2.log)"
cmp -s fly_first.txt runs/fly/flywheel.txt || fail "the resumed flywheel differs: $(cat runs/fly/flywheel.txt)"
echo "cli: all checks passed"
