#!/usr/bin/env bash
# Builds colearn and runs the whole test suite (Catch2 through CTest). Installs the
# packages it needs; the tests make their own small data, so no download. Safe to rerun.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"
cd "$ROOT/build"
ctest --output-on-failure -j "$(nproc)" "$@"
