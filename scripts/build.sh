#!/usr/bin/env bash
# Configures and builds dextrack in build/ (after installing what it needs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default
