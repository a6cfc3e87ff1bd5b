#!/usr/bin/env bash
# Configures and builds colearn into build/ (Release). Incremental and safe to rerun.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j "$(nproc)"
