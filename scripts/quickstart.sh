#!/usr/bin/env bash
# The main job: set up, build, generate the quickstart benchmark (built-in objects and motions,
# nothing to download) and evaluate the replay controller on every generalisation split.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/dextrack plugins
./build/bin/dextrack generate configs/quickstart.yaml
./build/bin/dextrack eval configs/quickstart.yaml
