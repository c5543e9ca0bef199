#!/usr/bin/env python3
"""The docs' figures against the tests' results (issue 15, "Figures in the docs come from the tests").

The tests record the figures they compute with fdem::testing::recordFigure (tests/common/figures.hpp)
into ${FDEM_FIGURES_DIR:-<build>/figures}/<test executable>.json. The docs mark each figure they
quote from a test:

    <!-- fig hertz.balance_error %.1e -->2.7e-3<!-- /fig -->

The marker names the figure and how it is written: an optional scale and a printf format,
"100*%.3f" for a fraction written as a percentage, "1e3*%.4f" for metres written in mm, "%d" for
a count; a "minus:" prefix writes a negative sign as the docs' "−" (U+2212). Exponents are written
the docs' way (2.7e-3, not 2.7e-03), and a value that rounds to zero without a sign.

  figures.py --check   lists every marked figure whose value in the docs is not the latest
                       result written the marker's way, or that has no result; exit 1 if any.
  figures.py --update  rewrites the marked values from the latest results (the docs' tables are
                       generated from the results this way); exit 1 if a marked figure has none.

Benchmark figures. A marker whose name is bench.<bench>.<benchmark>.<field> quotes the committed
results of a benchmark program (tests/perf, run on a Release build by tests/perf/run_benchmarks.sh,
never by ctest): docs/results/<bench>.json, Google Benchmark's own JSON (--benchmark_out). <benchmark>
is the benchmark's run name as the JSON writes it (BM_Step/fine_um:300/threads:1/mode:0/min_time:2.000/
real_time) and <field> a number of its entry: a user counter (triangle_steps_per_s, elements, ...),
items_per_second, real_time or cpu_time (in the entry's time_unit), or real_time_s / cpu_time_s
(in seconds); a median aggregate's "iterations" is its number of repetitions. With repetitions
the figure is the run's "median" aggregate (docs/performance.md quotes medians); a run without
aggregates gives the median of its repetitions. The run's context is
bench.<bench>.context.<field>: any key of the JSON's context (date, host_name, num_cpus, commit,
uncommitted, library_build_type, load_avg_end, ...), load_avg_1 / load_avg_5 / load_avg_15 for the
load average when the run started; a "%s" or "%.10s" spec writes a text (the date's day: %.10s).
These figures need no producer test: the check reads the committed results files, and a benchmark
that was not run has no result (fix: run tests/perf/run_benchmarks.sh, then --update).

Study figures. A marker whose name is study.<study>.<case>.<field> quotes the committed results of
a full-size study of the examples (minutes to half an hour a case, never run by ctest):
docs/results/study_<study>.json, written by tests/examples/run_studies.sh <study> from what each
case's report.json and run.json say. <case> is a key of the file's "cases" (hertz_cone_3d: 0.3mm,
0.2mm, 0.15mm; radial_cracks_3d: 10m_per_s, ...) and <field> the dotted path of a number or a text
in the case's object, its list items by their index: cone.angle_deg, run.elements,
run.wall_seconds, cracks.area_per_class.median, cracks.per_ply.plate.radial.full_pane_count,
cracks.per_ply.plate.radial.cracks.0.azimuth_deg, case.stage_wall_seconds.solve. A true/false is
the text "yes"/"no" (write it with %s); a null (no cone: no angle) is a figure without a value,
which the check reports, so a doc quotes only what the run has. The run's context is
study.<study>.context.<field> (date, commit, uncommitted, host_name, fdem_build_type, nice,
load_avg_end, wall_seconds, ..., and load_avg_1 / load_avg_5 / load_avg_15 when it started), as for
the benchmarks. These figures need no producer test either (fix for a missing one: run
tests/examples/run_studies.sh <study>, then --update).

--producers "exe:Suite.Test ..." names the tests that record (the tests docs_figures_match waits
for, tests/examples/figures.cmake); with --bin, an executable whose results file is missing or
older than the executable is run first on its producers (a check run on its own after a build).
Every figure a marker uses must come from a listed producer, so the list cannot fall behind the
tests without the check saying so.
"""

import argparse
import glob
import json
import math
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_DOCS = [os.path.join(ROOT, "docs", "verification.md"), os.path.join(ROOT, "docs", "performance.md")]
DEFAULT_BENCH_RESULTS = os.path.join(ROOT, "docs", "results")
# Benchmark run names hold "/" and ":" (BM_Step/fine_um:300/threads:1), hence both in a name.
MARKER = re.compile(r"<!-- fig (?P<name>[A-Za-z0-9._:/-]+)(?: (?P<spec>[^>]*?))? -->(?P<value>.*?)<!-- /fig -->")
SPEC = re.compile(r"^(?:(?P<scale>[-+0-9.eE]+)\*)?(?P<format>%[-+ #0]*[0-9]*(?:\.[0-9]+)?[defgis])$")
TIME_UNIT_SECONDS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
STUDY_PREFIX = "study_"  # docs/results/study_<study>.json: a study's results, not a benchmark's


def render(value, spec):
    """The value written as the marker's spec says."""
    spec = spec or "%.4g"
    typographic_minus = spec.startswith("minus:")
    if typographic_minus:
        spec = spec[len("minus:"):]
    match = SPEC.match(spec)
    if not match:
        raise ValueError(f"format '{spec}': expected [SCALE*]%FORMAT, e.g. 100*%.3f or %.2e")
    fmt = match.group("format")
    if fmt[-1] == "s":
        # A text (a benchmark run's date, host or commit), written as it is.
        if match.group("scale"):
            raise ValueError(f"format '{spec}': a text has no scale")
        return fmt % (value if isinstance(value, str) else repr(value))
    if isinstance(value, str):
        raise ValueError(f"format '{spec}': the figure is a text ('{value}'): write it with %s")
    scaled = value * float(match.group("scale") or 1.0)
    if fmt[-1] in "di":
        text = fmt % int(round(scaled))
    else:
        text = fmt % scaled
    # 2.7e-03 -> 2.7e-3, 1.4e+07 -> 1.4e7: the docs' way of writing exponents.
    text = re.sub(r"e([-+]?)0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), text)
    # -0.0 -> 0.0: a negative value below the printed digits is written as zero.
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    if typographic_minus:
        text = text.replace("-", "\u2212")
    return text


def _json_files(results_dir, what):
    """(path, content) of every *.json in results_dir, in name order; an unreadable one is named
    on stderr and skipped (its figures then show as missing)."""
    for path in sorted(glob.glob(os.path.join(results_dir, "*.json"))):
        try:
            with open(path, encoding="utf-8") as f:
                yield path, json.load(f)
        except (OSError, ValueError) as error:
            print(f"{path}: unreadable {what}: {error}", file=sys.stderr)


def load_results(results_dir):
    """name -> figure (the most recently recorded if two files hold the same name)."""
    figures = {}
    for path, data in _json_files(results_dir, "results file"):
        for figure in data.get("figures", []):
            figure = dict(figure, executable=data.get("executable", os.path.basename(path)[:-5]))
            name = figure["name"]
            if name not in figures or figure.get("recorded", 0) > figures[name].get("recorded", 0):
                figures[name] = figure
    return figures


def _entry_fields(entry):
    """The numbers of one benchmark entry, with the times in seconds as *_s."""
    fields = {k: v for k, v in entry.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    unit = TIME_UNIT_SECONDS.get(entry.get("time_unit", "ns"))
    if unit is not None:
        for key in ("real_time", "cpu_time"):
            if key in fields:
                fields[key + "_s"] = fields[key] * unit
    return fields


def load_bench_results(results_dir):
    """(name -> figure, for the bench.<bench>.<run>.<field> names of every docs/results/<bench>.json;
    "bench.<bench>.<run>." -> error message, for the runs that stopped with an error)."""
    figures, errors = {}, {}
    for path, data in _json_files(results_dir, "benchmark results"):
        bench = os.path.basename(path)[:-5]
        if bench.startswith(STUDY_PREFIX):
            continue  # a study's results (load_study_results)
        source = os.path.relpath(path, ROOT)

        def add(name, value, what):
            figures[f"bench.{bench}.{name}"] = {"value": value, "executable": bench, "test": what,
                                                 "source": source}

        context = data.get("context", {})
        for key, value in context.items():
            if isinstance(value, (str, int, float)) and not isinstance(value, bool):
                add(f"context.{key}", value, "context")
        for i, load in enumerate(context.get("load_avg", [])[:3]):
            add(f"context.load_avg_{(1, 5, 15)[i]}", load, "context")

        runs = {}
        for entry in data.get("benchmarks", []):
            run = entry.get("run_name", entry.get("name"))
            runs.setdefault(run, {"iterations": [], "median": None, "errors": []})
            if entry.get("error_occurred"):
                runs[run]["errors"].append(entry.get("error_message", "error"))
            elif entry.get("run_type") == "aggregate":
                if entry.get("aggregate_name") == "median":
                    runs[run]["median"] = entry
            else:
                runs[run]["iterations"].append(entry)
        for run, found in runs.items():
            if found["errors"]:
                errors[f"bench.{bench}.{run}."] = f"{source}: the run stopped: " + "; ".join(found["errors"])
                continue
            if found["median"] is not None:
                fields, what = _entry_fields(found["median"]), "median of %d repetitions" % len(found["iterations"] or [0])
                if not found["iterations"]:
                    what = "median aggregate"
            elif found["iterations"]:
                per_repetition = [_entry_fields(e) for e in found["iterations"]]
                keys = set.intersection(*(set(f) for f in per_repetition))
                fields = {k: statistics.median([f[k] for f in per_repetition]) for k in keys}
                what = "one run" if len(per_repetition) == 1 else f"median of {len(per_repetition)} runs"
            else:
                continue
            for key, value in fields.items():
                add(f"{run}.{key}", value, what)
    return figures, errors


def _flatten(value, prefix, out):
    """Every number and text of a JSON value by its dotted path (list items by index); true/false
    as "yes"/"no", null as None."""
    if isinstance(value, dict):
        for key, item in value.items():
            _flatten(item, f"{prefix}.{key}", out)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _flatten(item, f"{prefix}.{i}", out)
    elif isinstance(value, bool):
        out[prefix] = "yes" if value else "no"
    else:
        out[prefix] = value


def load_study_results(results_dir):
    """name -> figure, for the study.<study>.<case>.<field> and study.<study>.context.<field> names of
    every docs/results/study_<study>.json (tests/examples/run_studies.sh)."""
    figures = {}
    for path in sorted(glob.glob(os.path.join(results_dir, STUDY_PREFIX + "*.json"))):
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except (OSError, ValueError) as error:
            print(f"{path}: unreadable study results: {error}", file=sys.stderr)
            continue
        study = os.path.basename(path)[len(STUDY_PREFIX):-5]
        source = os.path.relpath(path, ROOT)
        parts = {"context": {}}
        context = data.get("context", {})
        _flatten(context, "context", parts["context"])
        for i, load in enumerate(context.get("load_avg", [])[:3]):
            parts["context"][f"context.load_avg_{(1, 5, 15)[i]}"] = load
        for case, figures_of_case in data.get("cases", {}).items():
            _flatten(figures_of_case, case, parts.setdefault("case " + case, {}))
        for what, flat in parts.items():
            for name, value in flat.items():
                figures[f"study.{study}.{name}"] = {"value": value, "executable": STUDY_PREFIX + study,
                                                    "test": what, "source": source}
    return figures


def parse_producers(text):
    """'exe:Suite.Test exe:Suite.Other' -> {exe: [Suite.Test, Suite.Other]}"""
    producers = {}
    for item in (text or "").replace(";", " ").split():
        exe, _, test = item.partition(":")
        producers.setdefault(exe, []).append(test)
    return producers


def run_missing(producers, bin_dir, results_dir):
    """Runs the producers of an executable whose results are missing or older than its build."""
    for exe, tests in sorted(producers.items()):
        binary = os.path.join(bin_dir, exe)
        results = os.path.join(results_dir, exe + ".json")
        if not os.path.exists(binary):
            continue
        if os.path.exists(results) and os.path.getmtime(results) >= os.path.getmtime(binary):
            continue
        print(f"{exe}: no results since it was built; running {' '.join(tests)}", flush=True)
        # Its own test failures are its own tests' business; what it recorded is checked below.
        subprocess.run([binary, "--gtest_filter=" + ":".join(tests)], stdout=subprocess.DEVNULL, check=False)


def markers(doc):
    with open(doc, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            for match in MARKER.finditer(line):
                yield number, match


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--update", action="store_true")
    parser.add_argument("--bin", help="the folder of the test executables (build/bin)")
    parser.add_argument("--results", help="the results folder (default: $FDEM_FIGURES_DIR, else BIN/../figures)")
    parser.add_argument("--producers", default="", help="'exe:Suite.Test ...': the tests that record")
    parser.add_argument("--bench-results", default=DEFAULT_BENCH_RESULTS,
                        help="the benchmarks' and studies' results folder (default: docs/results, committed)")
    parser.add_argument("docs", nargs="*", default=DEFAULT_DOCS)
    args = parser.parse_args()

    results_dir = args.results or os.environ.get("FDEM_FIGURES_DIR") or (
        os.path.join(os.path.dirname(os.path.abspath(args.bin)), "figures") if args.bin else os.path.join(ROOT, "build", "figures"))
    producers = parse_producers(args.producers)
    if args.bin and producers:
        run_missing(producers, args.bin, results_dir)
    results = load_results(results_dir)
    bench_results, bench_errors = load_bench_results(args.bench_results)
    study_results = load_study_results(args.bench_results)
    listed = {(exe, test) for exe, tests in producers.items() for test in tests}

    problems, checked, changed = [], 0, 0
    for doc in args.docs:
        with open(doc, encoding="utf-8") as f:
            text = f.read()
        where = os.path.relpath(doc, ROOT)

        def replace(match, line_of=lambda pos: text.count("\n", 0, pos) + 1):
            nonlocal checked, changed
            name, spec, quoted = match.group("name"), match.group("spec"), match.group("value")
            line = line_of(match.start())
            is_study = name.startswith("study.")
            # Committed results (a benchmark's or a study's), not a test's.
            is_bench = name.startswith("bench.") or is_study
            figure = (study_results if is_study else bench_results if is_bench else results).get(name)
            if figure is None:
                error = next((e for prefix, e in bench_errors.items() if name.startswith(prefix)), None)
                if is_study:
                    problems.append(f"{where}:{line}: {name}: no such study figure in {args.bench_results} "
                                    "(run tests/examples/run_studies.sh <study>; names are "
                                    "study.<study>.<case>.<field>)")
                elif is_bench and error:
                    problems.append(f"{where}:{line}: {name}: {error}")
                elif is_bench:
                    problems.append(f"{where}:{line}: {name}: no such benchmark figure in {args.bench_results} "
                                    "(run tests/perf/run_benchmarks.sh; names are bench.<bench>.<run name>.<field>)")
                else:
                    problems.append(f"{where}:{line}: {name}: no result in {results_dir} (which test records it?)")
                return match.group(0)
            if not is_bench and producers and (figure["executable"], figure.get("test", "")) not in listed:
                problems.append(f"{where}:{line}: {name} is recorded by {figure['executable']} "
                                f"{figure.get('test')}, which docs_figures_match does not wait for: "
                                "add it to tests/examples/figures.cmake")
            value = figure.get("value")
            if value is None or (not isinstance(value, str) and not math.isfinite(value)):
                problems.append(f"{where}:{line}: {name}: "
                                + (f"null in {figure['source']} (the run has no such figure)" if is_study
                                   else "the test recorded a non-finite value"
                                   + (f" ({figure.get('test')})" if is_bench else "")))
                return match.group(0)
            try:
                rendered = render(value, spec)
            except ValueError as error:
                problems.append(f"{where}:{line}: {name}: {error}")
                return match.group(0)
            checked += 1
            if rendered == quoted:
                return match.group(0)
            if args.check:
                origin = (f"{figure['source']}, {figure.get('test')}" if is_bench
                          else f"{figure['executable']} {figure.get('test')}")
                problems.append(f"{where}:{line}: {name}: the docs say {quoted}, the latest result is "
                                f"{rendered} ({origin}, {value!r})")
                return match.group(0)
            changed += 1
            print(f"{where}:{line}: {name}: {quoted} -> {rendered}")
            return match.group(0)[: match.start("value") - match.start()] + rendered + "<!-- /fig -->"

        new_text = MARKER.sub(replace, text)
        if args.update and new_text != text:
            temp = doc + ".tmp-figures"
            with open(temp, "w", encoding="utf-8") as f:
                f.write(new_text)
            os.replace(temp, doc)

    for problem in problems:
        print(problem)
    verb = "updated" if args.update else "differ or have no result"
    print(f"{checked} marked figures with results; {changed if args.update else len(problems)} {verb}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
