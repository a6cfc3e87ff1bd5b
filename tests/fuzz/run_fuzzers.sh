#!/usr/bin/env bash
# usage: tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET ...]
# Runs each libFuzzer target of a -DCOLEARN_FUZZ=ON build for SECONDS (all six unless
# targets are named), one after the other, from seed corpora made from the repository's
# own files (docs/fuzzing.md). The corpora grow in BUILD_DIR/fuzz/corpus/<target>; a
# finding is written to BUILD_DIR/fuzz/findings/ and ends the script with exit status 1.
set -euo pipefail
build=$(cd "$1" && pwd) seconds=$2
shift 2
root=$(cd "$(dirname "$0")/../.." && pwd)
targets=("$@")
((${#targets[@]} > 0)) || targets=(fuzz_idx fuzz_robot_log fuzz_checkpoint fuzz_overrides fuzz_experiment fuzz_plugin_loader)
bin=$build/tests/fuzz
work=$build/fuzz
mkdir -p "$work/findings"

seed() {  # seed TARGET DIR: the repository's files for TARGET's corpus
  local target=$1 dir=$2
  mkdir -p "$dir"
  case $target in
    fuzz_idx | fuzz_robot_log | fuzz_checkpoint)
      local made=$work/made-seeds
      [[ -d $made ]] || "$bin/fuzz_seeds" "$made"
      cp "$made/${target#fuzz_}"/* "$dir/" ;;
    fuzz_experiment)
      # Every experiment and group option of the repository, named after its path.
      (cd "$root" && git ls-files 'experiments/*.yaml' 2>/dev/null || find experiments -name '*.yaml') |
        while read -r f; do cp "$root/$f" "$dir/$(tr / _ <<< "$f")"; done ;;
    fuzz_overrides)
      # The override arguments of every `colearn run|validate` command in the docs; the first
      # byte says whether the command sweeps (-m).
      local n=0 line
      grep -rhoE 'colearn (run|validate) [^`|]*' "$root/README.md" "$root/docs" "$root/experiments" "$root/plugins" \
        --include=*.md --include=*.yaml | sort -u | while read -r line; do
        local args mode='\x00'
        args=$(xargs -n1 printf '%s\n' <<< "$line" 2>/dev/null | grep -E '^[+~]|=' | grep -v '^-') || continue
        grep -qE '(^| )(-m|--multirun)( |$)' <<< "$line" && mode='\x01'
        n=$((n + 1))
        { printf "$mode"; printf '%s' "$args"; } > "$dir/docs-$n"
      done ;;
    fuzz_plugin_loader)
      cp "$build"/lib/colearn/plugins/libcolearn_activation_identity.so "$dir/"
      head -c 8388 "$dir/libcolearn_activation_identity.so" > "$dir/cut_short.so" ;;
  esac
}

for target in "${targets[@]}"; do
  corpus=$work/corpus/$target
  [[ -d $corpus ]] || seed "$target" "$corpus"
  echo "fuzz: $target for ${seconds}s ($(ls "$corpus" | wc -l) inputs in $corpus)"
  # Memory: the CI machine has 24 GiB for everything; a configuration that needs more than
  # 2 GiB must be refused by its estimate before it is built (docs/limits.md).
  if ! "$bin/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=30 \
      -print_final_stats=1 -artifact_prefix="$work/findings/$target-" "$corpus" > "$work/$target.log" 2>&1; then
    tail -n 60 "$work/$target.log"
    echo "fuzz: $target FOUND A PROBLEM; the input is in $work/findings/ (log: $work/$target.log)" >&2
    exit 1
  fi
  grep -E '^stat::(number_of_executed_units|peak_rss_mb)|^Done ' "$work/$target.log" | tr '\n' ' '
  echo
done
echo "fuzz: ${#targets[@]} targets, ${seconds}s each, no finding"
