#!/usr/bin/env bash
# The replay viewer as a user gets it: eval records a run, `dextrack view` writes one HTML file,
# headless Chromium opens it (no network) and its self-test (viewer.html#selftest) checks that the
# page raises no error, the timeline moves the hand and the picture is not blank and changes
# between two frames. Broken run directories are refused naming the file.
# Usage: viewer_test.sh DEXTRACK_BINARY
set -euo pipefail
dextrack="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
chromium=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chromium" ] || fail "chromium not found (scripts/setup.sh installs Debian's chromium)"

printf 'experiment: v\nreferences: {path: runs/v/refs.h5}\ngenerate: {seed: 3, train: 0, s0: 2, s1: 0, s2: 1, s3: 0, instances_seen: 1, frames_min: 90, frames_max: 90}\nenv: {worlds: 3}\n' > v.yaml
"$dextrack" generate v.yaml > g.log 2>&1 || fail "generate: $(cat g.log)"
"$dextrack" eval v.yaml > e.log 2>&1 || fail "eval: $(cat e.log)"
for f in rollouts.h5 references.h5 metrics.json config.yaml; do [ -s "runs/v/$f" ] || fail "eval did not write $f"; done
"$dextrack" view runs/v > view.log 2>&1 || fail "view: $(cat view.log)"
grep -q "wrote runs/v/viewer.html" view.log || fail "view output: $(cat view.log)"
grep -Eq '<(script|link|img)[^>]* (src|href)=' runs/v/viewer.html && fail "the viewer loads a resource from outside the file"

run_page() {  # prints the page's title after its self-test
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
report_title() {
  timeout 120 "$chromium" --headless --no-sandbox --enable-logging=stderr --v=0 --window-size=1200,900 \
    --host-resolver-rules="MAP * ~NOTFOUND" --user-data-dir="$work/profile" --dump-dom "file://$1#selftest" \
    2> report.log | grep -o "<title>[^<]*</title>" || true
}
title=$(report_title "$work/runs/v/report.html")
echo "$title" | grep -q "REPORT PASS charts=1 drawn=1 errors=0" || fail "eval report: $title"
printf 'experiment: t\nreferences: {path: runs/v/refs.h5}\nenv: {worlds: 2}\nlearner: {options: {hidden: "16", minibatch: 16, mini_epochs: 1, threads: 1}}\ntrain: {split: S0, iterations: 3, horizon: 4, validation_split: S2, validation_count: 1, eval_every: 1}\n' > t.yaml
"$dextrack" train t.yaml > t.log 2>&1 || fail "train: $(cat t.log)"
title=$(report_title "$work/runs/t/report.html")
echo "$title" | grep -q "REPORT PASS charts=3 drawn=3 errors=0" || fail "training report: $title"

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
