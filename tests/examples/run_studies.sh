#!/usr/bin/env bash
# Runs a full-size study of the examples (minutes to half an hour a case: too long for ctest) and
# writes its results, what each case's report.json and run.json say, to
# docs/results/study_<study>.json: the committed "latest results" that docs/verification.md
# quotes (its <!-- fig study.<study>.<case>.<field> --> markers; issue 15, "Figures in the docs
# come from the tests"). ctest never runs a study; docs_figures_match only checks that the doc
# quotes these files (tests/docs/figures.py, tests/examples/figures.cmake).
#
#   tests/examples/run_studies.sh STUDY [CASE...]
#   python3 tests/docs/figures.py --update      # then rewrite the doc's figures from the results
#
# STUDY and its cases (default: all of them):
#   hertz_cone_3d     examples/hertz_cone_3d.yaml meshed, solved and reported at impact-zone
#                     element sizes of 0.3, 0.2 (the example's own) and 0.15 mm: cases 0.3mm,
#                     0.2mm, 0.15mm (the scene copy's `element_size: 0.2 mm, transition` edited,
#                     as the ctest example_hertz_cone_3d_cone edits it)
#   radial_cracks_3d  `fdem run examples/radial_cracks_3d.yaml`: cases 10m_per_s, 20m_per_s,
#                     40m_per_s, 80m_per_s (a subset edits the workflow copy's sweep list)
# A run of some cases replaces the whole file with them (markers of the others then fail the
# check, naming what is missing).
# Environment:
#   FDEM            the fdem binary (default: <repo>/build/bin/fdem); its build type is read from
#                   the CMakeCache.txt of the build it sits in (bin/..)
#   FDEM_STUDY_DIR  where the cases run (default: a new temporary folder, removed on success;
#                   given, it is kept); a failed case's outputs and logs are kept and named
#
# Each case records, as their producers write them (docs/output.md): from report.json `cone`,
# `cracks` (counts, areas per class, per glass ply its first crack and radial cracks),
# `fragments` (glass pieces), `energy_balance`, a few `impact_summary` figures; from the
# solve's run.json under `run` (elements, nodes, steps, dt, threads, wall_seconds, ...); from
# mesh_report.json's checks under `mesh` the impact zone's element sizes and, per glass ply, the
# cohesive zone's length and its elements; under `case` the study's parameter and the wall time
# of each stage as run here. The file's context: date, host_name, num_cpus, commit (HEAD when
# the study ran), uncommitted and uncommitted_files (tracked files under the sources and examples
# that differ from HEAD then), fdem (its path), fdem_sha256 and fdem_built (the binary's time:
# the binary may be older than HEAD, or built from a working tree), fdem_version,
# fdem_build_type, nice (the niceness it ran at), load_avg at the start and load_avg_end,
# wall_seconds of the whole study. The machine is shared: the load averages say how much it was.
# Exit 0 when every case ran; 1 when one failed (the results file is left as it was); 2 on bad
# arguments.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
fdem=${FDEM:-$root/build/bin/fdem}

usage() { sed -n '2,40p' "$0" | sed 's/^# \{0,1\}//'; }
(($#)) || { usage >&2; exit 2; }
case $1 in -h|--help) usage; exit 0 ;; esac
study=$1
shift
case $study in
  hertz_cone_3d) all=(0.3mm 0.2mm 0.15mm) ;;
  radial_cracks_3d) all=(10m_per_s 20m_per_s 40m_per_s 80m_per_s) ;;
  *) echo "run_studies.sh: no study '$study' (hertz_cone_3d, radial_cracks_3d)" >&2; exit 2 ;;
esac
cases=("$@")
((${#cases[@]})) || cases=("${all[@]}")
for c in "${cases[@]}"; do
  [[ " ${all[*]} " == *" $c "* ]] || { echo "run_studies.sh: $study has no case '$c' (${all[*]})" >&2; exit 2; }
done
[[ -x $fdem ]] || { echo "run_studies.sh: no fdem binary at $fdem (set FDEM)" >&2; exit 2; }
fdem=$(cd "$(dirname "$fdem")" && pwd)/$(basename "$fdem")

if [[ -n ${FDEM_STUDY_DIR:-} ]]; then
  work=$FDEM_STUDY_DIR keep=1
  mkdir -p "$work"
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/fdem_study_${study}.XXXXXX") keep=0
fi
work=$(cd "$work" && pwd)
fail() {
  echo "run_studies.sh: $study: $1 (outputs and logs kept in $work); docs/results/study_$study.json left as it was" >&2
  exit 1
}

cd "$root"
build_cache=$(dirname "$(dirname "$fdem")")/CMakeCache.txt
build_type=unknown
[[ -f $build_cache ]] && build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build_cache")
[[ $build_type == Release ]] || echo "run_studies.sh: warning: $fdem is a '$build_type' build; the wall times are a Release build's elsewhere" >&2
context=$work/context.json
python3 - "$context" "$fdem" "$build_type" "$study" <<'EOF'
import datetime, hashlib, json, os, socket, subprocess, sys
path, fdem, build_type, study = sys.argv[1:5]
def git(*args):
    return subprocess.run(["git", *args], capture_output=True, text=True, check=True).stdout
uncommitted = git("status", "--porcelain", "--untracked-files=no", "--", "common", "preprocess", "solver",
                  "postprocess", "workflows", "examples", "CMakeLists.txt", "cmake").splitlines()
with open("/proc/loadavg") as f:
    load = [float(x) for x in f.read().split()[:3]]
version = subprocess.run([fdem, "--version"], capture_output=True, text=True).stdout.strip()
context = {
    "study": study,
    "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    "host_name": socket.gethostname(),
    "num_cpus": os.cpu_count(),
    "commit": git("rev-parse", "--short=12", "HEAD").strip(),
    "uncommitted": len(uncommitted),
    "uncommitted_files": [line[3:] for line in uncommitted],
    "fdem": fdem,
    "fdem_sha256": hashlib.sha256(open(fdem, "rb").read()).hexdigest(),
    "fdem_built": datetime.datetime.fromtimestamp(os.path.getmtime(fdem), datetime.timezone.utc)
                  .strftime("%Y-%m-%dT%H:%M:%SZ"),
    "fdem_version": version.split()[-1] if version else "",
    "fdem_build_type": build_type,
    "nice": os.nice(0),
    "omp_num_threads": os.environ.get("OMP_NUM_THREADS", ""),
    "load_avg": load,
}
with open(path, "w", encoding="utf-8") as f:
    json.dump(context, f, indent=2)
EOF
started=$(date +%s.%N)
echo "== $study: ${cases[*]} with $fdem ($build_type) in $work (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2

# A stage timed: "<stage> <seconds>" appended to the case's stages.txt; its output in <stage>.log.
stage() {
  local dir=$1 name=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >"$dir/$name.log" 2>&1 || fail "$(basename "$dir"): $name failed: $(tail -n 3 "$dir/$name.log" | tr '\n' ' ')"
  t1=$(date +%s.%N)
  awk -v n="$name" -v a="$t0" -v b="$t1" 'BEGIN { printf "%s %.3f\n", n, b - a }' >>"$dir/stages.txt"
}

case_dirs=()
case $study in
  hertz_cone_3d)
    for c in "${cases[@]}"; do
      size=${c%mm}
      dir=$work/$c
      rm -rf "$dir"
      mkdir -p "$dir"
      scene=$dir/scene.yaml
      edit="s/element_size: 0.2 mm, transition/element_size: $size mm, transition/"
      sed -e "$edit" examples/hertz_cone_3d.yaml >"$scene"
      grep -q "element_size: $size mm, transition" "$scene" || fail "case $c: the scene's impact-zone size was not edited"
      printf '{"element_size": %s, "scene_edit": "%s"}\n' "$(awk -v s="$size" 'BEGIN { printf "%.6g", s / 1000 }')" "$edit" >"$dir/case.json"
      echo "== $c: mesh, solve, post (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
      stage "$dir" mesh "$fdem" -q mesh "$scene" --out "$dir/mesh"
      stage "$dir" solve "$fdem" solve "$scene" --mesh "$dir/mesh/mesh.msh" --out "$dir/results"
      stage "$dir" post "$fdem" -q post "$dir/results" --out "$dir/report"
      echo "== $c: solve $(sed -n 's/^solve //p' "$dir/stages.txt") s" >&2
      case_dirs+=("$c=$dir")
    done
    ;;
  radial_cracks_3d)
    workflow=$work/radial_cracks_3d.yaml
    cp examples/radial_cracks_3d.yaml "$workflow"
    speeds=$(for c in "${cases[@]}"; do printf '"%s m/s", ' "${c%m_per_s}"; done)
    sed -i "s|impactor.velocity: \[.*\]|impactor.velocity: [${speeds%, }]|" "$workflow"
    grep -q "impactor.velocity: \[${speeds%, }\]" "$workflow" || fail "the workflow's sweep was not edited"
    rm -rf "$work/run"
    echo "== fdem run: ${cases[*]} (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    mkdir -p "$work/workflow"
    stage "$work/workflow" run "$fdem" run "$workflow" --out "$work/run"
    for c in "${cases[@]}"; do
      dir=$work/run/impactor.velocity=$c
      [[ -f $dir/report/report.json ]] || fail "case $c: no report.json in $dir"
      printf '{"speed": %s}\n' "${c%m_per_s}" >"$dir/case.json"
      # The stages' wall times as the workflow's manifest records them.
      python3 - "$work/run/manifest.json" "impactor.velocity=$c" >"$dir/stages.txt" <<'EOF'
import json, sys
manifest, name = json.load(open(sys.argv[1])), sys.argv[2]
case = next(c for c in manifest["cases"] if c["name"] == name)
for stage in ("mesh", "solve", "post"):
    s = case["stages"][stage]
    if s.get("status") != "done":
        sys.exit(f"{name}: {stage} is {s.get('status')}")
    print(stage, s["wall_seconds"])
EOF
      case_dirs+=("$c=$dir")
    done
    ;;
esac

mkdir -p docs/results
out=docs/results/study_$study.json
temp=$out.tmp
python3 - "$context" "$temp" "$started" "${case_dirs[@]}" <<'EOF' || { rm -f "$temp"; fail "reading the results failed"; }
import json, math, sys, time
context_path, out, started, *cases = sys.argv[1:]

def pick(obj, keys):
    return {k: obj[k] for k in keys if k in obj}

def case_figures(directory):
    report = json.load(open(f"{directory}/report/report.json"))
    run = json.load(open(f"{directory}/results/run.json"))
    mesh_checks = {c["name"]: c.get("details", {})
                   for c in json.load(open(f"{directory}/mesh/mesh_report.json")).get("checks", [])}
    case = json.load(open(f"{directory}/case.json"))
    if run.get("status") != "completed":
        sys.exit(f"{directory}: run.json status {run.get('status')} ({run.get('stop_reason')})")
    if report.get("dimension") != 3:
        sys.exit(f"{directory}: not a 3D report")
    case["stage_wall_seconds"] = {}
    with open(f"{directory}/stages.txt") as f:
        for line in f:
            stage, seconds = line.split()
            case["stage_wall_seconds"][stage] = float(seconds)
    cracks = report["cracks"]
    glass = [p["name"] for p in report.get("plies", []) if p.get("brittle")]
    per_ply = {}
    for ply in glass:
        entry = cracks.get("per_ply", {}).get(ply, {})
        kept = pick(entry, ["first_crack_time", "area_per_class"])
        if "radial" in entry:
            kept["radial"] = {k: v for k, v in entry["radial"].items() if k != "count_note"}
        per_ply[ply] = kept
    firsts = [p["first_crack_time"] for p in per_ply.values() if isinstance(p.get("first_crack_time"), (int, float))]
    summary = report.get("impact_summary", {})
    return {
        "case": case,
        "cone": report.get("cone", {}),
        "cracks": dict(pick(cracks, ["triangles", "broken_triangles", "area_per_class"]),
                       first_crack_time=min(firsts) if firsts else None, per_ply=per_ply),
        "fragments": pick(report.get("fragments", {}), ["glass_pieces", "pieces"]),
        "energy_balance": report.get("energy_balance", {}),
        "mass_conservation": pick(report.get("mass_conservation", {}), ["conserved", "relative_error"]),
        "impact_summary": dict(pick(summary, ["peak_contact_force", "peak_time", "contact_start",
                                              "impactor_initial_velocity", "impactor_final_velocity"]),
                               fracture_energy=summary.get("energy", {}).get("fracture")),
        # The mesh's sizes at the impact and the cohesive zone in elements (mesh_report.json checks).
        "mesh": {"impact_zone": pick(mesh_checks.get("resolution_impact_zone", {}),
                                     ["asked", "mean", "max", "cells", "surface_mean", "surface_faces"]),
                 "cohesive_zone": {p["name"]: pick(p, ["cohesive_zone_length", "elements_per_cohesive_zone",
                                                       "mean_size", "region"])
                                   for p in mesh_checks.get("cohesive_zone", {}).get("plies", [])}},
        "run": dict(pick(run, ["status", "elements", "nodes", "steps", "dt", "stable_dt", "threads",
                               "simulated_time", "wall_seconds", "element_steps_per_second",
                               "energy_balance_error"]),
                    mesh_sha256=run.get("mesh", {}).get("sha256"),
                    joints=run.get("fracture", {}).get("joints"),
                    broken_joints=run.get("fracture", {}).get("broken_joints")),
    }

context = json.load(open(context_path))
with open("/proc/loadavg") as f:
    context["load_avg_end"] = float(f.read().split()[0])
context["wall_seconds"] = time.time() - float(started)
results = {"context": context, "cases": {}}
for item in cases:
    name, _, directory = item.partition("=")
    results["cases"][name] = case_figures(directory)
with open(out, "w", encoding="utf-8") as f:
    json.dump(results, f, indent=2)
    f.write("\n")
EOF
mv "$temp" "$out"
echo "== $study: $out ($(python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['context']['wall_seconds']), 's')" "$out"), load average now $(cut -d' ' -f1-3 /proc/loadavg))" >&2
((keep)) || rm -rf "$work"
echo "Now: python3 tests/docs/figures.py --update   (then review and commit docs/results and docs/verification.md)" >&2
