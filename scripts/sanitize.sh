#!/usr/bin/env bash
# The sanitizer pass of CI (.ci/run runs it after scripts/test.sh): the whole tree built
# with clang 14, AddressSanitizer and UndefinedBehaviorSanitizer (RelWithDebInfo; the
# plugins get the same flags as the host that loads them; any report ends the process;
# leak checking on) in its own build folder, the whole test suite run there (every fuzz
# target's committed corpus and regression inputs among it), then each libFuzzer target's
# deterministic CI run: a fixed seed and run count (tests/fuzz/ci_fuzz.sh, docs/fuzzing.md).
#
#   scripts/sanitize.sh                     # build-sanitize/, suite, CI fuzz runs
#   COLEARN_FUZZ_CI=0 scripts/sanitize.sh   # suite only
#
# Installs clang-14 and its sanitizer runtimes (libclang-rt-14-dev) if they are missing.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${COLEARN_SANITIZE_BUILD_DIR:-$ROOT/build-sanitize}
FUZZ_CI=${COLEARN_FUZZ_CI:-1}

"$ROOT/scripts/install-deps.sh"
missing=()
for p in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} > 0)); then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  echo "sanitize: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# COLEARN_BUILD_PYTHON=OFF: an extension module built with AddressSanitizer cannot be loaded
# by Debian's uninstrumented python3 (the sanitizer runtime must come first in the process),
# so the Python module, the python plant and their tests run in the GCC pass only.
# -ffp-contract=off: no multiply-add is fused (clang 14 fuses within a statement by default,
# GCC 12 across statements even with -std=c++17: its ISO-mode exception is C's; checked with
# `g++ -std=c++17 -O2 -march=x86-64-v3 -S`), so this build's rounding does not hang on where
# the compiler chose to fuse. It checks memory and undefined behaviour, not pinned numbers:
# tests/regression is built for the default GCC build only (tests/regression/README.md).
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -ffp-contract=off"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_C_FLAGS="$sanitize" -DCMAKE_CXX_FLAGS="$sanitize" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCOLEARN_FUZZ=ON -DCOLEARN_BUILD_PYTHON=OFF > /dev/null
cmake --build "$BUILD" -j "$(nproc)"

# Every report is fatal (-fno-sanitize-recover, halt_on_error) and fails the test that
# made it; child processes (the CLI tests run `colearn`) inherit these options.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:strict_init_order=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=report_objects=1
(cd "$BUILD" && ctest --output-on-failure -j "$(nproc)" "$@")

if [[ $FUZZ_CI != 0 ]]; then
  "$ROOT/tests/fuzz/ci_fuzz.sh" "$BUILD"
fi
