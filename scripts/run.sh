#!/usr/bin/env bash
# The main job from a fresh machine: install packages, build, fetch MNIST, run the
# default experiment (or the experiment file given, with overrides). Safe to rerun.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/scripts/install-deps.sh" --with-data
"$ROOT/scripts/build.sh"
"$ROOT/scripts/fetch-data.sh"
EXPERIMENT=${1:-$ROOT/experiments/default.yaml}
shift || true
exec "$ROOT/build/bin/colearn" run "$EXPERIMENT" "$@"
