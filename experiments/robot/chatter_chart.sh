#!/usr/bin/env bash
# Chart of the chattering sweep: online chatter_d2 and tracking RMS error (mean and std over
# seeds) per activation x plant condition x learning signal (x gain rule), log scale, from a sweep
# folder of experiments/robot/chattering.yaml. Writes <sweep>/chattering.png and
# <sweep>/chattering.dat (the plotted numbers).
#   experiments/robot/chatter_chart.sh runs/<stamp>-robot_chattering-sweep
set -euo pipefail
sweep=${1:?usage: chatter_chart.sh SWEEP_FOLDER}
csv="$sweep/sweep.csv"
[ -f "$csv" ] || { echo "chatter_chart: no $csv" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "chatter_chart: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 2; }
dat="$sweep/chattering.dat"
# sweep.csv quotes fields with commas (the plant.params map): turn those commas into ';'
# first, so plain awk (mawk or gawk) can split on ','.
sed -E ':a;s/("[^",]*),([^"]*")/\1;\2/;ta' "$csv" | awk -F, '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  {
    p = $col["plant.params"]
    cond = "ideal"
    if (p ~ /latency_steps: *1/) cond = "latency1"
    else if (p ~ /latency_steps: *2/) cond = "latency2"
    else if (p ~ /noise/) cond = "noise"
    sig = $col["control.track.learning_signal"] == "commanded" ? "cmd" : "meas"
    if ("learner.params.online.delay_aware" in col && $col["learner.params.online.delay_aware"] == "true") sig = sig "/aware"
    printf "%s/%s/%s %s %s %s %s %s %s\n", $col["learner.params.hidden_activation"], cond, sig,
      $col["online_chatter_d2_mean"], $col["online_chatter_d2_std"],
      $col["frozen_chatter_d2_mean"], $col["online_rms_error_mean"], $col["online_rms_error_std"],
      $col["frozen_rms_error_mean"]
  }' > "$dat"
gnuplot <<GNUPLOT
set terminal pngcairo size 2400,1000 font ",10" noenhanced
set output "$sweep/chattering.png"
set multiplot layout 2,1 title "UR5e C1 tracking: online vs frozen, mean ± std over seeds"
set style data histograms
set style histogram errorbars gap 1 lw 1
set style fill solid 0.6 border -1
set logscale y
set grid ytics
set xtics rotate by -40 noenhanced
set key top left
set ylabel "chatter d2 of q_dot_cmd (rad/s per step)"
plot "$dat" using 2:3:xtic(1) title "online", "" using 4:(0) title "frozen"
set ylabel "tracking RMS error (m)"
plot "$dat" using 5:6:xtic(1) title "online", "" using 7:(0) title "frozen"
unset multiplot
GNUPLOT
echo "$sweep/chattering.png"
