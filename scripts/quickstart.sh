#!/usr/bin/env bash
# The main job: set up, build, and run the quickstart experiment (built-in data, no downloads).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/dextrack plugins
./build/bin/dextrack simulate configs/quickstart.yaml
