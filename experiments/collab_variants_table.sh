#!/usr/bin/env bash
# The collaborative layer's variants as a Markdown table: per dataset x collab_input x
# collab_gain_scale, over the seeds, the test accuracy of the collaborative output, of the
# best head of each run, and their difference (collaborative - best head, in points:
# mean ± std, worst and best seed), and how far apart the heads are (best - worst head).
# From a sweep folder of experiments/collab_variants.yaml:
#   experiments/collab_variants_table.sh runs/<stamp>-collab_variants-sweep
set -euo pipefail
sweep=${1:?usage: collab_variants_table.sh SWEEP_FOLDER}
root=$(cd "$(dirname "$0")/.." && pwd)
colearn=${COLEARN:-$root/build/bin/colearn}
[ -x "$colearn" ] || { echo "collab_variants_table: $colearn not built (scripts/build.sh)" >&2; exit 2; }
# The report quotes fields with commas (the learner.params maps of the variants): turn those
# commas into ';' first, so plain awk (mawk or gawk) can split on ','.
"$colearn" report "$sweep" --format csv --metrics 'test_acc_*' | sed -E ':a;s/("[^",]*),([^"]*")/\1;\2/;ta' | awk -F, '
  function col(name, fallback) { return (name in c) ? $c[name] : fallback }
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  col("status") != "completed" { skipped++; next }
  {
    best = -1; worst = 2
    for (j = 1; ("test_acc_sub" j) in c; j++) {
      a = $c["test_acc_sub" j] + 0
      if (a > best) best = a
      if (a < worst) worst = a
    }
    collab = col("test_acc_collab") + 0
    # The variant: its own keys, or one map axis `learner.params` (experiments/collab_variants.yaml).
    p = col("learner.params", "")
    input = col("learner.params.collab_input", "heads")
    if (match(p, /collab_input: *[a-z_]+/)) { input = substr(p, RSTART, RLENGTH); sub(/collab_input: */, "", input) }
    scale = col("learner.params.finetune.collab_gain_scale", "1")
    if (match(p, /collab_gain_scale: *[0-9.e+-]+/)) { scale = substr(p, RSTART, RLENGTH); sub(/collab_gain_scale: */, "", scale) }
    key = col("dataset", col("dataset.params.preset", "-")) " | " input " | " scale
    if (!(key in n)) { order[++cells] = key; lo[key] = 1e9; hi[key] = -1e9 }
    d = 100 * (collab - best)
    n[key]++; spread[key] += 100 * (best - worst); cs[key] += 100 * collab; bs[key] += 100 * best; ds[key] += d; dq[key] += d * d
    if (d < lo[key]) lo[key] = d
    if (d > hi[key]) hi[key] = d
  }
  END {
    print "| dataset | collab_input | collab_gain_scale | runs | collaborative (%) | best head (%) | collaborative - best head (points) | worst, best seed | heads: best - worst (points) |"
    print "|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= cells; i++) {
      k = order[i]; m = n[k]; v = dq[k] / m - (ds[k] / m) ^ 2
      s = (v > 0 && m > 1) ? sqrt(v * m / (m - 1)) : 0
      printf "| %s | %d | %.2f | %.2f | %+.2f ± %.2f | %+.2f, %+.2f | %.2f |\n", k, m, cs[k] / m, bs[k] / m, ds[k] / m, s,
        lo[k], hi[k], spread[k] / m
    }
    if (skipped) printf "\n(%d runs not completed are left out; colearn sweep status tells which)\n", skipped
  }'
