#!/usr/bin/env bash
# What leaves dextrack for other tools, from a tiny training run: its TensorBoard event file read
# by an independent decoder against train.csv (tensorboard_check.py); `dextrack export`, whose
# policy.pt Debian's python3-torch loads and checks against the actions dextrack recorded
# (export_check.py). The formats it cannot check are refused with the reason; a directory
# without a run is named.
# Usage: export_test.sh DEXTRACK_BINARY
set -euo pipefail
dextrack="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > x.yaml <<YAML
experiment: x
references: {path: runs/x/refs.h5}
generate: {seed: 5, train: 2, s0: 0, s1: 0, s2: 0, s3: 0, instances_seen: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 1}
env: {worlds: 2, threads: 1}
learner: {options: {hidden: '16,16', minibatch: 16, mini_epochs: 1, threads: 1}}
train: {split: train, iterations: 2, horizon: 8, validation_count: 1, eval_every: 1}
track: {split: train, count: 2, samples: 4, horizon: 2, tracker: sampling}
eval: {controller: policy, splits: [val]}
YAML
"$dextrack" generate x.yaml > g.log 2>&1 || fail "generate: $(cat g.log)"
"$dextrack" train x.yaml > t.log 2>&1 || fail "train: $(cat t.log)"
/usr/bin/python3 "$here/tensorboard_check.py" runs/x || fail "the TensorBoard events do not match train.csv"
# last.ckpt: best.ckpt may still be the untrained policy, whose actions are all zero.
"$dextrack" export runs/x/last.ckpt --samples 100 > x.log 2>&1 || fail "export: $(cat x.log)"
grep -q "100 recorded observations" x.log || fail "export output: $(cat x.log)"
/usr/bin/python3 "$here/export_check.py" runs/x/export runs/x/last.ckpt || fail "the exported policy does not check"

# Data other tools read: demonstrations in robomimic's layout; every dataset describes itself.
"$dextrack" track x.yaml > k.log 2>&1 || fail "track: $(cat k.log)"
"$dextrack" export-demos x.yaml > d.log 2>&1 || fail "export-demos: $(cat d.log)"
grep -q "wrote runs/x/demonstrations.robomimic.hdf5: 2 demos" d.log || fail "export-demos output: $(cat d.log)"
/usr/bin/python3 "$here/robomimic_check.py" runs/x/demonstrations.robomimic.hdf5 2 || fail "robomimic layout"
"$dextrack" eval x.yaml eval.checkpoint=runs/x/last.ckpt > e.log 2>&1 || fail "eval: $(cat e.log)"
/usr/bin/python3 - runs/x/rollouts.h5 <<'PY' || fail "rollouts lack actions or rewards"
import sys, h5py
with h5py.File(sys.argv[1]) as f:
    for name, g in f["sequences"].items():
        assert g["actions"].shape == g["hand_qpos"].shape and g["rewards"].shape == (g["hand_qpos"].shape[0],), name
        assert abs(g["actions"][1:]).max() > 0 and (g["actions"][0] == 0).all(), name
PY
/usr/bin/python3 -c "import json; p = json.load(open('runs/x/metrics.json'))['provenance']; assert p['dextrack'] and 'dextrack.physics.mujoco' in p['plugins'], p" ||
  fail "metrics.json lacks provenance"
/usr/bin/python3 "$here/described_check.py" runs best || fail "datasets without description or units"

set +e
msg=$("$dextrack" export runs/x --format onnx 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "onnx: not shipped" || fail "onnx: $status $msg"
"$dextrack" export runs/x --out best > x.log 2>&1 || fail "export of a run directory: $(cat x.log)"
grep -q "exported runs/x/best.ckpt" x.log && [ -s best/policy.pt ] || fail "export of a run directory: $(cat x.log)"
msg=$("$dextrack" export nowhere 2>&1); status=$?
[ "$status" -ne 0 ] && echo "$msg" | grep -q "nowhere: no such run directory or checkpoint" || fail "missing run: $status $msg"
echo "export: ok"
