#!/usr/bin/env bash
# Runs the benchmarks of tests/perf on a Release build and writes their results, Google
# Benchmark's own JSON, to docs/results/<bench>.json: the committed "latest results" that
# docs/performance.md quotes (its <!-- fig bench.<bench>.<run>.<field> --> markers; issue 15,
# "Figures in the docs come from the tests"). Benchmarks are not timed tests: ctest never runs
# them; it only checks (docs_figures_match) that the doc quotes these files.
#
#   tests/perf/run_benchmarks.sh [BENCH...] [-- BENCHMARK_FLAGS...]
#   python3 tests/docs/figures.py --update      # then rewrite the doc's figures from the results
#
# BENCH: bench_meshing bench_solver bench_contact_detection bench_element_forces bench_tet_solver
#        bench_contact_forces3d
#        (default: all).
# Environment:
#   FDEM_BENCH_BUILD        the Release build folder (default: <repo>/build-release; configured
#                           here with -DCMAKE_BUILD_TYPE=Release -DFDEM_BUILD_BENCHMARKS=ON if new)
#   FDEM_BENCH_REPETITIONS  repetitions of every benchmark (default 3); the doc quotes the
#                           median aggregate of the repetitions
# BENCHMARK_FLAGS go to every benchmark program as they are (e.g. --benchmark_filter=mode:2);
# the results file then holds only what was run, so a filtered run replaces the whole file.
#
# Each JSON's context (Google Benchmark's: date, host_name, num_cpus, load_avg at the start,
# library_build_type, which is the Debian benchmark library's own) gets, from here: commit (HEAD),
# uncommitted (tracked files under the benchmarks' sources that differ from HEAD: the binary is
# built from the working tree), fdem_build_type, repetitions, omp_wait_policy, and, added after
# the run, load_avg_end (the 1-minute load average when the program ended). The machine is shared:
# the load averages say how much it was.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${FDEM_BENCH_BUILD:-$root/build-release}
repetitions=${FDEM_BENCH_REPETITIONS:-3}
all=(bench_meshing bench_solver bench_contact_detection bench_element_forces bench_tet_solver
     bench_contact_forces3d)

benches=()
extra=()
while (($#)); do
  case $1 in
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    bench_*) benches+=("$1"); shift ;;
    *) echo "run_benchmarks.sh: unknown argument '$1' (benchmarks: ${all[*]}; flags after --)" >&2; exit 2 ;;
  esac
done
((${#benches[@]})) || benches=("${all[@]}")
for b in "${benches[@]}"; do
  [[ " ${all[*]} " == *" $b "* ]] || { echo "run_benchmarks.sh: no benchmark '$b' (${all[*]})" >&2; exit 2; }
done
[[ $repetitions =~ ^[1-9][0-9]*$ ]] || { echo "run_benchmarks.sh: FDEM_BENCH_REPETITIONS must be a positive integer" >&2; exit 2; }

if [[ ! -f $build/CMakeCache.txt ]]; then
  generator=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DFDEM_BUILD_TESTS=ON \
        -DFDEM_BUILD_BENCHMARKS=ON
fi
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
if [[ $build_type != Release ]]; then
  echo "run_benchmarks.sh: $build is a '$build_type' build; benchmarks run on Release builds only" >&2
  exit 2
fi
for option in FDEM_SANITIZE FDEM_FUZZ; do
  if grep -q "^$option:BOOL=ON" "$build/CMakeCache.txt"; then
    echo "run_benchmarks.sh: $build has $option=ON; benchmarks need a plain Release build" >&2
    exit 2
  fi
done
cmake --build "$build" -j "$(getconf _NPROCESSORS_ONLN)" --target "${benches[@]}"

cd "$root"
commit=$(git rev-parse --short=12 HEAD)
uncommitted=$(git status --porcelain --untracked-files=no -- common preprocess solver tests/perf tests/common \
              CMakeLists.txt cmake | wc -l)
mkdir -p docs/results
# The benchmarks ran with passive waiting, as fdem runs itself (docs/performance.md).
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
failed=()
for b in "${benches[@]}"; do
  out=docs/results/$b.json
  temp=$out.tmp
  echo "== $b ($repetitions repetitions; load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
  # A benchmark that fails keeps its last results file; the others still run.
  if ! "$build/bin/$b" --benchmark_out="$temp" --benchmark_out_format=json \
      --benchmark_repetitions="$repetitions" \
      --benchmark_context="commit=$commit,uncommitted=$uncommitted,fdem_build_type=$build_type,repetitions=$repetitions,omp_wait_policy=$OMP_WAIT_POLICY" \
      "${extra[@]}"; then
    echo "== $b FAILED: $out left as it was" >&2
    rm -f "$temp"
    failed+=("$b")
    continue
  fi
  # The load when it ended, next to Google Benchmark's load when it started.
  python3 - "$temp" <<'EOF'
import json, os, sys
path = sys.argv[1]
with open(path, encoding="utf-8") as f:
    data = json.load(f)
with open("/proc/loadavg") as f:
    data["context"]["load_avg_end"] = float(f.read().split()[0])
with open(path, "w", encoding="utf-8") as f:
    json.dump(data, f, indent=2)
    f.write("\n")
EOF
  mv "$temp" "$out"
  echo "== $b: $out" >&2
done
if ((${#failed[@]})); then
  echo "run_benchmarks.sh: failed: ${failed[*]}" >&2
  exit 1
fi
echo "Now: python3 tests/docs/figures.py --update   (then review and commit docs/results and docs/performance.md)" >&2
