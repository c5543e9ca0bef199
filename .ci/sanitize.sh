#!/usr/bin/env bash
# Builds fdem with AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ and runs the unit
# and verification tests (the GoogleTest cases) under them; see docs/reliability.md.
#   .ci/sanitize.sh [extra ctest arguments]
# The command-line cases of tests/examples are left out: they mesh and solve whole examples, which
# under ASan at -O1 take several times their normal minutes, and what they exercise beyond the
# GoogleTest cases is the CLI's argument handling, not memory-sensitive code.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
jobs=$(getconf _NPROCESSORS_ONLN)
"$root/.ci/install-deps.sh"
mkdir -p "$build"
# -O1 -g: ASan's reports need the line numbers, and -O1 keeps the slow verification cases within
# minutes (-O0 is 3x slower still). No -DNDEBUG: the asserts are checks too.
cmake -S "$root" -B "$build" -DFDEM_SANITIZE=ON -DFDEM_BUILD_BENCHMARKS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" > "$build/sanitize.log" 2>&1 \
  || { cat "$build/sanitize.log" >&2; exit 1; }
start=$(date +%s)
cmake --build "$build" -j "$jobs" >> "$build/sanitize.log" 2>&1 \
  || { tail -n 60 "$build/sanitize.log" >&2; echo "build failed: see $build/sanitize.log" >&2; exit 1; }
echo "build: $(( $(date +%s) - start )) s"

# Every error is fatal and fails its test: ASan stops at the first report anyway; UBSan is built
# with -fno-sanitize-recover and told to print the stack. Leaks are checked at exit
# (detect_leaks=1). The suppression file holds only what tests/fuzz/lsan.supp justifies.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
cd "$build"
# -R picks the GoogleTest cases (named Suite.Case, with a dot, which no CLI case of tests/examples
# has) and the fuzz regression replays (replay_*).
tests='\.|^replay_'
# The cases that render pictures go through Xvfb and Mesa's GL driver, which leaks 240 bytes per
# process (LeakSanitizer: realloc/calloc in the driver, unloaded by exit, so its stack names no
# module a suppression could match). They run in a second pass with the leak check off; ASan's
# and UBSan's other checks stay on.
rendering='^(Pictures|HeadlessDisplay)\.'
start=$(date +%s)
status=0
ctest --output-on-failure -j "$jobs" --timeout 1800 -R "$tests" -E "$rendering" "$@" || status=$?
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
  ctest --output-on-failure -j "$jobs" --timeout 1800 -R "$rendering" "$@" || status=$?
echo "ctest: $(( $(date +%s) - start )) s, exit $status"
exit $status
