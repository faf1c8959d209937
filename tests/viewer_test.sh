#!/usr/bin/env bash
# Seeing a run, as a user gets it: eval records a run and writes its report, `dextrack view` writes one HTML file,
# headless Chromium opens it (no network) and its self-test (viewer.html#selftest) checks that the
# page raises no error, the timeline moves the hand and the picture is not blank and changes
# between two frames; the report's plots draw; `dextrack render` writes PNG frames, a contact sheet
# and an MP4 of any engine's rollout. Broken run directories are refused naming the file.
# Usage: viewer_test.sh DEXTRACK_BINARY
set -euo pipefail
dextrack="$1"
tools="$(cd "$(dirname "$0")/../tools" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
chromium=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chromium" ] || fail "chromium not found (scripts/setup.sh installs Debian's chromium)"

printf 'experiment: v\nreferences: {path: runs/v/refs.h5}\ngenerate: {seed: 3, train: 0, s0: 2, s1: 0, s2: 1, s3: 0, instances_seen: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\nenv: {worlds: 3}\n' > v.yaml
"$dextrack" generate v.yaml > g.log 2>&1 || fail "generate: $(cat g.log)"
"$dextrack" eval v.yaml > e.log 2>&1 || fail "eval: $(cat e.log)"
for f in rollouts.h5 references.h5 metrics.json config.yaml; do [ -s "runs/v/$f" ] || fail "eval did not write $f"; done
"$dextrack" view runs/v > view.log 2>&1 || fail "view: $(cat view.log)"
grep -q "wrote runs/v/viewer.html" view.log || fail "view output: $(cat view.log)"
grep -Eq '<(script|link|img)[^>]* (src|href)=' runs/v/viewer.html && fail "the viewer loads a resource from outside the file"

run_page() {  # prints a page's title after its self-test (the viewer's or the report's)
  timeout 120 "$chromium" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --enable-logging=stderr --v=0 --window-size=960,640 --host-resolver-rules="MAP * ~NOTFOUND" --virtual-time-budget=10000 \
    --user-data-dir="$work/profile" --dump-dom "file://$1#selftest" 2> chromium.log |
    grep -o "<title>[^<]*</title>" || true
}
title=$(run_page "$work/runs/v/viewer.html")
echo "$title" | grep -q "SELFTEST PASS" || fail "viewer self-test: $title $(grep -i 'console\|uncaught' chromium.log | head -5)"
if grep -q "Uncaught" chromium.log; then fail "console errors: $(grep Uncaught chromium.log | head -3)"; fi

# The run report: tables and plots, in the same browser; a training run's report has its curves.
[ -s runs/v/report.html ] || fail "eval wrote no report.html"
grep -q "<a href=\"viewer.html\">" runs/v/report.html || fail "the report does not link the viewer"
title=$(run_page "$work/runs/v/report.html")
echo "$title" | grep -q "REPORT PASS charts=1 drawn=1 errors=0 sequences_sorted=yes" || fail "eval report: $title"
seq_link=$(grep -o 'viewer.html#sequence=[^"]*' runs/v/report.html | tail -1)
[ -n "$seq_link" ] || fail "the report's sequence table links no sequence in the viewer"
# The link opens the viewer on that sequence (the page's title names the sequence shown).
page=$(timeout 120 "$chromium" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
  --window-size=960,640 --host-resolver-rules="MAP * ~NOTFOUND" --virtual-time-budget=5000 \
  --user-data-dir="$work/profile_link" --dump-dom "file://$work/runs/v/$seq_link" 2> /dev/null || true)
grep -q "<title>dextrack viewer: ${seq_link#viewer.html#sequence=}</title>" <<< "$page" ||
  fail "viewer at $seq_link: $(echo "$page" | grep -o "<title>[^<]*</title>\|id=.status.[^<]*" | head -3)"
printf 'experiment: t\nreferences: {path: runs/v/refs.h5}\nenv: {worlds: 2}\nlearner: {options: {hidden: "16", minibatch: 16, mini_epochs: 1, threads: 1}}\ntrain: {split: S0, iterations: 3, horizon: 4, validation_split: S2, validation_count: 1, eval_every: 1}\n' > t.yaml
"$dextrack" train t.yaml > t.log 2>&1 || fail "train: $(cat t.log)"
title=$(run_page "$work/runs/t/report.html")
echo "$title" | grep -q "REPORT PASS charts=3 drawn=3 errors=0" || fail "training report: $title"

# Offscreen rendering (MuJoCo on OSMesa) of the recorded rollout, of a rollout made in another
# engine (ODE: only the recorded states are drawn), and of a reference file.
"$dextrack" render runs/v --frames 0,45,89 > r.log 2>&1 || fail "render: $(cat r.log)"
seq=$(sed -n "s/^rendered '\([^']*\)'.*/\1/p" r.log)
for f in frame_0000 frame_0045 frame_0089; do
  head -c 8 "runs/v/frames/$seq/$f.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || fail "$f.png is not a PNG"
done
cmp -s "runs/v/frames/$seq/frame_0000.png" "runs/v/frames/$seq/frame_0089.png" && fail "frames 0 and 89 are the same picture"
/usr/bin/python3 - "runs/v/frames/${seq}_contact_sheet.png" <<'PY' || fail "contact sheet size"
import struct, sys
data = open(sys.argv[1], "rb").read(24)
w, h = struct.unpack(">II", data[16:24])
sys.exit(0 if (w, h) == (3 * 480, 360) else 1)
PY
if command -v ffmpeg > /dev/null; then [ -s "runs/v/frames/$seq.mp4" ] || fail "no MP4 with ffmpeg present"; fi
grep -q 'href="frames/"' runs/v/report.html || fail "the report does not link the rendered frames"
printf 'experiment: vo\nplugins: {physics: dextrack.physics.ode}\nreferences: {path: runs/v/refs.h5}\nenv: {worlds: 3}\neval: {splits: [S2]}\n' > vo.yaml
"$dextrack" eval vo.yaml > eo.log 2>&1 || fail "eval in ODE: $(cat eo.log)"
"$dextrack" render runs/vo --frames 0,89 --no-video > ro.log 2>&1 || fail "render of an ODE rollout: $(cat ro.log)"
"$dextrack" render runs/v/refs.h5 --frames 0,30 --no-video > rr.log 2>&1 || fail "render of a reference file: $(cat rr.log)"
ls runs/v/refs_frames/*_contact_sheet.png > /dev/null || fail "no contact sheet of the reference file"
# A human reference: its keypoints and bones, no hand plugin; camera options.
/usr/bin/python3 "$tools/../tests/make_hand_keypoints.py" hand.npy
/usr/bin/python3 "$tools/import_keypoints.py" hand.npy human.h5 --object box:0.03,0.03,0.03 > hi.log 2>&1 || fail "import: $(cat hi.log)"
"$dextrack" render human.h5 --frames 0,89 --no-video --camera fixed --size 320x240 > rh.log 2>&1 || fail "render of a human reference: $(cat rh.log)"
/usr/bin/python3 - human_frames/hand_contact_sheet.png <<'PY' || fail "human contact sheet size"
import struct, sys
data = open(sys.argv[1], "rb").read(24)
sys.exit(0 if struct.unpack(">II", data[16:24]) == (2 * 320, 240) else 1)
PY
cmp -s human_frames/hand/frame_0000.png human_frames/hand/frame_0089.png && fail "human frames 0 and 89 are the same picture"
"$dextrack" render human.h5 --frames 0 --no-video --camera follow-hand > rh2.log 2>&1 || fail "follow-hand: $(cat rh2.log)"
set +e
msg=$("$dextrack" render human.h5 --size 12x9 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "expected WIDTHxHEIGHT, 16 to 4096 pixels each" || fail "bad --size: $msg"
# Plots as files (Debian's matplotlib): training curves and per-split bars of two runs.
/usr/bin/python3 "$tools/plot_run.py" runs/t runs/v --out plots > p.log 2>&1 || fail "plot_run: $(cat p.log)"
for f in plots/training.svg plots/splits.svg; do grep -q "<svg" "$f" || fail "$f is not an SVG"; done
cp -r runs/t runs/tbad && sed -i '3s/.*/3,x/' runs/tbad/train.csv
set +e
msg=$(/usr/bin/python3 "$tools/plot_run.py" runs/tbad 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/tbad/train.csv:3: " || fail "broken train.csv: $msg"
# Learning curves of methods over seeds (validation success and reward against transitions).
/usr/bin/python3 "$tools/learning_curves.py" "a=runs/t,runs/t" "b=runs/t" --out curves.svg > lc.log 2>&1 || fail "learning_curves: $(cat lc.log)"
grep -q "^| transitions | a: val success (%) | a: val reward/step | b: val success (%)" lc.log &&
  grep -q "^| 24 | " lc.log && grep -q "^a: best mean validation success .* (2 seeds)" lc.log || fail "learning_curves table: $(cat lc.log)"
grep -q "<svg" curves.svg || fail "curves.svg is not an SVG"
set +e
msg=$(/usr/bin/python3 "$tools/learning_curves.py" "a=runs/v" 2>&1); status=$?
set -e
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/v/train.csv: missing" || fail "learning_curves without train.csv: $msg"
# Two runs (methods: MuJoCo and ODE here) in one page, side by side.
"$dextrack" view runs/v runs/vo --out both.html > vb.log 2>&1 || fail "view of two runs: $(cat vb.log)"
title=$(run_page "$work/both.html")
echo "$title" | grep -q "SELFTEST PASS" || fail "two-run viewer self-test: $title"
grep -q '"dir":"runs/vo"' both.html || fail "the two-run page lacks the second run"

# The same run, viewed with one named sequence and side-by-side choices, still passes.
name=$("$dextrack" view runs/v --max 1 | sed -n 's/^wrote \(.*\) (.*/\1/p')
[ "$name" = "runs/v/viewer.html" ] || fail "view --max: $name"

# Broken run directories: the file is named, nothing is shown empty.
set +e
cp -r runs/v runs/broken
rm runs/broken/rollouts.h5
msg=$("$dextrack" view runs/broken 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/broken/rollouts.h5: missing" || fail "missing rollouts: $msg"
head -c 1000 runs/v/rollouts.h5 > runs/broken/rollouts.h5
msg=$("$dextrack" view runs/broken 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/broken/rollouts.h5" || fail "truncated rollouts: $msg"
cp runs/v/rollouts.h5 runs/broken/rollouts.h5
echo "{ not json" > runs/broken/metrics.json
msg=$("$dextrack" view runs/broken 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/broken/metrics.json: not valid JSON" || fail "corrupt metrics: $msg"
msg=$("$dextrack" view runs/v --sequences nope 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "no sequence 'nope'" || fail "unknown sequence: $msg"
msg=$("$dextrack" view runs/nothing 2>&1); status=$?
[ "$status" -eq 2 ] && echo "$msg" | grep -q "runs/nothing/config.yaml: missing" || fail "not a run dir: $msg"
set -e
echo "viewer: all checks passed"
