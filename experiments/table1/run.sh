#!/usr/bin/env bash
# Reruns the Table I study on real MNIST and prints it beside the paper's numbers.
# Usage: experiments/table1/run.sh [OUT_DIR]   (default runs/table1; ~15-25 min on 2 cores)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
OUT=${1:-runs/table1}
COLEARN=${COLEARN:-$ROOT/build/bin/colearn}
"$ROOT/scripts/fetch-data.sh"
folders=()
for f in collab_depth3 collab_depth6 sgd_d1 sgd_d2 sgd_d3 sgd_d5 sgd_d6; do
  folders+=("$("$COLEARN" run "$HERE/$f.yaml" --out "$OUT" --quiet | tail -n 1)") || true
done
"$COLEARN" report "${folders[@]}" --reference "$HERE/paper.yaml" | tee "$OUT/table1.md"
