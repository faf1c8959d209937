#!/usr/bin/env bash
# Installs the SDK and the host, builds examples/out_of_tree_hand against the installed SDK with
# find_package(dextrack_sdk), and checks that the installed dextrack loads it.
# Usage: out_of_tree_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"
src="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src/examples/out_of_tree_hand" -B "$work/plugin" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/plugin" > "$work/build.log"
out=$(DEXTRACK_PLUGIN_PATH="$work/plugin" "$work/prefix/bin/dextrack" plugins)
echo "$out"
echo "$out" | grep -q "example.hand.two_finger" || { echo "FAIL: the out-of-tree plugin was not loaded"; exit 1; }
echo "$out" | grep -q "dextrack.physics.mujoco" || { echo "FAIL: the installed host lost its own plugins"; exit 1; }
if echo "$out" | grep -q "Refused"; then echo "FAIL: something was refused"; exit 1; fi
echo "out-of-tree plugin: OK"
