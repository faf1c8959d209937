#!/usr/bin/env bash
# The fuzz harnesses' smoke run: builds fuzz/ with clang (libFuzzer, AddressSanitizer, UBSan) into
# BUILD_DIR/fuzz, writes the seed corpus, and runs each harness for a fixed number of inputs from a
# fixed seed (repeatable). A crash, a sanitizer report or a leak of ours fails it; without clang++
# it is skipped (exit 77). A long run: README, "Fuzzing".
# Usage: fuzz_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1"
out="$2/fuzz"
command -v clang++ > /dev/null || { echo "skipped: no clang++ (scripts/setup.sh installs clang)"; exit 77; }
cmake -S "$src/fuzz" -B "$out" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > "$out.configure.log" 2>&1 ||
  { cat "$out.configure.log"; exit 1; }
cmake --build "$out" -j2 > "$out.build.log" 2>&1 || { tail -40 "$out.build.log"; exit 1; }
corpus="$out/corpus"
rm -rf "$corpus"
"$out/make_seeds" "$corpus" > /dev/null
mkdir -p "$corpus/config"
cp "$src"/configs/*.yaml "$corpus/config/"
# libhdf5's own leaks on damaged files are suppressed (fuzz/lsan.supp); its huge allocations on
# damaged headers return null as they do outside the sanitizer, and HDF5 refuses the file.
export ASAN_OPTIONS=allocator_may_return_null=1
export LSAN_OPTIONS="suppressions=$src/fuzz/lsan.supp"
cd "$out"
# The config harness runs without the leak check: LeakSanitizer's scan at exit of its large
# process (yaml-cpp's nodes over thousands of inputs) takes minutes.
for run in config:2000:0 references:1500:1 checkpoint:5000:1 dynamixel:20000:1; do
  IFS=: read -r harness runs leaks <<< "$run"
  if ! ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=$leaks" "./fuzz_$harness" -seed=1 -runs="$runs" -rss_limit_mb=1536 \
      -timeout=20 -artifact_prefix="$out/$harness-" "$corpus/$harness" > "$harness.log" 2>&1; then
    grep -E "ERROR|SUMMARY|#[0-9]+ 0x" "$harness.log" | head -20
    echo "FAIL: fuzz_$harness found an input that breaks it: $(ls "$out/$harness-"* 2>/dev/null | head -1)"
    exit 1
  fi
  echo "fuzz_$harness: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$harness.log")"
done
