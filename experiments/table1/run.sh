#!/usr/bin/env bash
# Reruns the Table I study on real MNIST and prints it beside the paper's numbers; draws
# its figures into OUT_DIR/figures/ and the results page OUT_DIR/report.html.
# Usage: experiments/table1/run.sh [OUT_DIR]   (default runs/table1)
# The seven runs are independent single-threaded processes: JOBS of them (default: the
# number of cores) run at once, the two long collaborative runs first, so that the short
# SGD runs fill the other core. Each run's numbers do not depend on JOBS.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
OUT=${1:-runs/table1}
COLEARN=${COLEARN:-$ROOT/build/bin/colearn}
JOBS=${JOBS:-$(nproc)}
"$ROOT/scripts/fetch-data.sh"
runs=(collab_depth6 collab_depth3 sgd_d6 sgd_d5 sgd_d3 sgd_d2 sgd_d1)  # longest first
printed=(collab_depth3 collab_depth6 sgd_d1 sgd_d2 sgd_d3 sgd_d5 sgd_d6)  # the table's order
folder_of=$(mktemp -d)
trap 'rm -rf "$folder_of"' EXIT
failed=0
for f in "${runs[@]}"; do
  while (($(jobs -rp | wc -l) >= JOBS)); do wait -n || failed=1; done
  ("$COLEARN" run "$HERE/$f.yaml" --out "$OUT" --quiet | tail -n 1 > "$folder_of/$f") &
done
while (($(jobs -rp | wc -l) > 0)); do wait -n || failed=1; done
folders=()
for f in "${printed[@]}"; do
  [[ -s $folder_of/$f ]] && folders+=("$(cat "$folder_of/$f")") || echo "table1: the $f run did not finish" >&2
done
# The table, its figures (OUT/figures/) and the results page over OUT (OUT/report.html).
"$COLEARN" report "${folders[@]}" --reference "$HERE/paper.yaml" --figures "$OUT" | tee "$OUT/table1.md"
"$COLEARN" report "$OUT" --html > /dev/null
exit "$failed"
