#!/usr/bin/env bash
# Issue 13, item 2: test accuracy of `update: deferred` against `update: sequential` on real
# MNIST, the same experiment and seeds in both modes. Runs EXPERIMENT (default:
# experiments/default.yaml, 3 pretraining + 7 fine-tuning epochs) once per seed and mode, then
# prints per seed the final test accuracy of the collaborative output and of every head, the
# means over the seeds, and the verdict for the claim "within 0.05 points", read as 0.05
# percentage points (|mean deferred - mean sequential| <= 0.0005 in accuracy).
#
# From the top of the repository, with build/bin/colearn built and MNIST in
# $COLEARN_DATA_DIR/mnist (default data/mnist):
#   benchmarks/deferred_accuracy.sh                                   # seeds 1..5, 10 runs
#   SEEDS="1 2" benchmarks/deferred_accuracy.sh dataset.params.limit_train=2000 dataset.params.limit_test=1000
# Environment: EXPERIMENT, SEEDS (default "1 2 3 4 5"), RANK (deferred_rank, default: the
# learner's, 8), OUT (parent folder of the runs, default runs/deferred_accuracy), COLEARN
# (default build/bin/colearn). Further arguments are overrides given to every run.
set -euo pipefail
cd "$(dirname "$0")/.."
colearn=${COLEARN:-build/bin/colearn}
experiment=${EXPERIMENT:-experiments/default.yaml}
seeds=${SEEDS:-1 2 3 4 5}
out=${OUT:-runs/deferred_accuracy}
[ -x "$colearn" ] || { echo "deferred_accuracy: $colearn not built (scripts/build.sh)" >&2; exit 2; }
[ -f "$experiment" ] || { echo "deferred_accuracy: no experiment $experiment" >&2; exit 2; }
mkdir -p "$out"
rank_override=()
[ -n "${RANK:-}" ] && rank_override=("learner.params.deferred_rank=$RANK")

# The "final" block of a summary.json: "test_acc_<output>": value lines, as output=value.
finals() {
  awk '/^  "final": \{/ { inside = 1; next }
       inside && /^  \}/ { exit }
       inside && /"test_acc_/ { gsub(/[",]/, ""); sub(/^ *test_acc_/, ""); sub(/: /, "="); print }' "$1/summary.json"
}

table=$(mktemp)
trap 'rm -f "$table"' EXIT
for seed in $seeds; do
  for mode in sequential deferred; do
    overrides=("seed=$seed" "learner.params.update=$mode")
    [ "$mode" = deferred ] && overrides+=("${rank_override[@]}")
    start=$(date +%s)
    folder=$("$colearn" run "$experiment" "${overrides[@]}" "$@" --out "$out" --quiet | tail -n 1)
    [ -f "$folder/summary.json" ] || { echo "deferred_accuracy: seed $seed $mode: no summary.json in '$folder'" >&2; exit 1; }
    status=$(awk -F'"' '/^  "status":/ { print $4 }' "$folder/summary.json")
    [ "$status" = completed ] || { echo "deferred_accuracy: seed $seed $mode: run $folder is '$status'" >&2; exit 1; }
    line="$seed $mode"
    for kv in $(finals "$folder"); do line+=" $kv"; done
    echo "$line" >>"$table"
    echo "seed $seed $mode: $(finals "$folder" | tr '\n' ' ')($(( $(date +%s) - start )) s, $folder)"
  done
done

echo
awk '
  { seed = $1; mode = $2
    for (i = 3; i <= NF; i++) { split($i, kv, "="); acc[seed, mode, kv[1]] = kv[2]; if (!(kv[1] in known)) { known[kv[1]] = 1; outs[++n] = kv[1] } }
    if (!(seed in seen)) { seen[seed] = 1; seeds[++s] = seed } }
  END {
    printf "| seed |"; for (o = 1; o <= n; o++) printf " %s seq | %s def |", outs[o], outs[o]; print ""
    printf "|---|"; for (o = 1; o <= n; o++) printf "---|---|"; print ""
    for (i = 1; i <= s; i++) {
      printf "| %s |", seeds[i]
      for (o = 1; o <= n; o++) {
        a = acc[seeds[i], "sequential", outs[o]]; b = acc[seeds[i], "deferred", outs[o]]
        printf " %.4f | %.4f |", a, b; sum_a[o] += a; sum_b[o] += b
      }
      print ""
    }
    printf "| mean |"; for (o = 1; o <= n; o++) printf " %.5f | %.5f |", sum_a[o] / s, sum_b[o] / s; print ""
    print ""
    verdict = 0
    for (o = 1; o <= n; o++) {
      d = 100 * (sum_b[o] - sum_a[o]) / s
      ok = (d <= 0.05 && d >= -0.05)
      if (outs[o] == "collab" && !ok) verdict = 1
      printf "%s: mean deferred - mean sequential = %+.3f points (%s the 0.05-point tolerance)\n", outs[o], d, ok ? "within" : "OUTSIDE"
    }
    printf "verdict (collaborative output, %d seeds): %s\n", s, verdict ? "FAIL" : "PASS"
    exit verdict
  }' "$table"
