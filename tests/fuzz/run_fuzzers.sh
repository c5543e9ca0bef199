#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -DFDEM_FUZZ=ON) in build-fuzz/ and runs each in turn for
# SECONDS_PER_TARGET (default 300), then prints executions, time and findings per target.
#   tests/fuzz/run_fuzzers.sh [SECONDS_PER_TARGET] [TARGET...]   (targets: scene workflow msh vtu)
# A finding (crash, sanitizer report, leak, hang over FUZZ_TIMEOUT s, more than 2 GB) stops that target;
# its input is in build-fuzz/findings/<target>/. Fix the cause, copy the input to
# tests/fuzz/regressions/<target>/ (ctest replays it), and run again. Exit status: the number
# of targets with a finding. See docs/reliability.md.
# FUZZ_NO_BUILD=1 skips the configure and build (the targets are built already).
# FUZZ_RUNS=N stops each target after N executions (libFuzzer's -runs) if that comes first.
# FUZZ_JOBS=N runs N processes per target on one corpus (libFuzzer's -jobs/-workers; -runs and the
# time then hold per process, and the executions printed are their sum).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build-fuzz"
seconds=${1:-300}
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(scene workflow msh vtu)

cxx=${CXX_FUZZ:-clang++}
cc=${CC_FUZZ:-clang}
command -v "$cxx" > /dev/null || { echo "run_fuzzers.sh needs clang++ (Debian: clang)" >&2; exit 1; }

# A hang is an input that runs longer than this. 30 s rather than 10: the scene reader's element
# count estimate is bounded by design, but with its first budget (200000 cells, since cut to
# 20000) it took 1-3 s in a Release build on this loaded 2-core machine and over 10 s with ASan and
# coverage (tests/data/bad/impossible_mesh_size.yaml): slow, not endless.
timeout=${FUZZ_TIMEOUT:-30}

mkdir -p "$build"
log="$build/build.log"
if [[ -z "${FUZZ_NO_BUILD:-}" ]]; then
  # -O1 -g: libFuzzer's recommendation (fast enough, stacks readable); asserts stay on.
  cmake -S "$root" -B "$build" -DFDEM_FUZZ=ON -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" \
    -DFDEM_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" > "$log" 2>&1 \
    || { tail -n 40 "$log" >&2; exit 1; }
  build_targets=()
  for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
  cmake --build "$build" -j "$(getconf _NPROCESSORS_ONLN)" --target "${build_targets[@]}" >> "$log" 2>&1 \
    || { tail -n 60 "$log" >&2; echo "build failed: see $log" >&2; exit 1; }
fi

# The seed corpora: the repository's own inputs (libFuzzer reads directories recursively; new
# inputs go to the first, build-fuzz/corpus/<target>, which later runs start from).
seeds() {
  case "$1" in
    scene) echo "$root/tests/fuzz/corpus/scene $root/examples $root/tests/data" ;;
    workflow) echo "$root/tests/fuzz/corpus/workflow $root/tests/data/workflows $root/examples" ;;
    msh) echo "$root/tests/fuzz/corpus/msh" ;;
    vtu) echo "$root/tests/fuzz/corpus/vtu" ;;
  esac
}
# The longest input libFuzzer makes: its default, the largest seed (for msh, the mesher's 21 kB
# mesh; fdem's .msh parser is linear in the input and takes microseconds for that).
max_len() {
  echo 0
}
dictionary() {
  case "$1" in
    scene | workflow) echo "$root/tests/fuzz/yaml.dict" ;;
    *) echo "$root/tests/fuzz/$1.dict" ;;
  esac
}

# Errors are fatal: UBSan is compiled without recovery (CMakeLists.txt) and told to print the
# stack; leaks are checked per input (-detect_leaks=1) and at exit.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE

summary=()
failed=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  rm -f "$findings"/*
  read -r -a seed_dirs <<< "$(seeds "$t")"
  echo "== fuzz_$t: $seconds s" >&2
  jobs=${FUZZ_JOBS:-1}
  parallel=()
  # libFuzzer writes each job's output to fuzz-<i>.log in the working directory.
  jobs_dir="$build/jobs/$t"
  rm -rf "$jobs_dir" && mkdir -p "$jobs_dir"
  [[ $jobs -gt 1 ]] && parallel=(-jobs="$jobs" -workers="$jobs")
  start=$(date +%s.%N)
  status=0
  # -close_fd_mask=1: the readers' stdout is noise; stderr keeps the reports.
  (cd "$jobs_dir" && "$build/bin/fuzz_$t" -max_total_time="$seconds" -timeout="$timeout" \
    -rss_limit_mb=2048 -detect_leaks=1 -max_len="$(max_len "$t")" -runs="${FUZZ_RUNS:--1}" \
    -print_final_stats=1 -close_fd_mask=1 -dict="$(dictionary "$t")" "${parallel[@]}" \
    -artifact_prefix="$findings/" "$corpus" "${seed_dirs[@]}") > "$build/fuzz_$t.log" 2>&1 \
    || status=$?
  elapsed=$(echo "$(date +%s.%N) - $start" | bc)
  if [[ $jobs -gt 1 ]]; then
    cat "$jobs_dir"/fuzz-*.log >> "$build/fuzz_$t.log"
    executions=$(cat "$jobs_dir"/fuzz-*.log | grep -o 'stat::number_of_executed_units: [0-9]*' \
      | awk '{n += $2} END {print n}')
  else
    executions=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/fuzz_$t.log" | awk '{print $2}' | tail -1)
  fi
  # libFuzzer also keeps its slowest input (slow-unit-*, over 10 s): reported, not a finding.
  found=$(find "$findings" -type f ! -name 'slow-unit-*' | wc -l)
  printf -v line '%-9s %12s executions %8.0f s %10.0f exec/s %3d findings %6d corpus files (exit %d)' \
    "$t" "${executions:-?}" "$elapsed" "$(echo "${executions:-0} / $elapsed" | bc -l)" "$found" \
    "$(find "$corpus" -type f | wc -l)" "$status"
  summary+=("$line")
  echo "$line" >&2
  if [[ $status -ne 0 || $found -ne 0 ]]; then
    failed=$((failed + 1))
    grep -m1 -E 'ERROR|SUMMARY|internal failure|deadly|timeout|out-of-memory' "$build/fuzz_$t.log" >&2 || true
    echo "   findings in $findings/, log $build/fuzz_$t.log" >&2
  fi
done
echo
echo "target        executions       time       rate   findings   corpus"
printf '%s\n' "${summary[@]}"
exit $failed
