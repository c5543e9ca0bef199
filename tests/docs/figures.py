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
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_DOCS = [os.path.join(ROOT, "docs", "verification.md"), os.path.join(ROOT, "docs", "performance.md")]
MARKER = re.compile(r"<!-- fig (?P<name>[A-Za-z0-9._-]+)(?: (?P<spec>[^>]*?))? -->(?P<value>.*?)<!-- /fig -->")
SPEC = re.compile(r"^(?:(?P<scale>[-+0-9.eE]+)\*)?(?P<format>%[-+ #0]*[0-9]*(?:\.[0-9]+)?[defgi])$")


def render(value, spec):
    """The value written as the marker's spec says."""
    spec = spec or "%.4g"
    typographic_minus = spec.startswith("minus:")
    if typographic_minus:
        spec = spec[len("minus:"):]
    match = SPEC.match(spec)
    if not match:
        raise ValueError(f"format '{spec}': expected [SCALE*]%FORMAT, e.g. 100*%.3f or %.2e")
    scaled = value * float(match.group("scale") or 1.0)
    fmt = match.group("format")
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


def load_results(results_dir):
    """name -> figure (the most recently recorded if two files hold the same name)."""
    figures = {}
    for path in sorted(glob.glob(os.path.join(results_dir, "*.json"))):
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except (OSError, ValueError) as error:
            print(f"{path}: unreadable results file: {error}", file=sys.stderr)
            continue
        for figure in data.get("figures", []):
            figure = dict(figure, executable=data.get("executable", os.path.basename(path)[:-5]))
            name = figure["name"]
            if name not in figures or figure.get("recorded", 0) > figures[name].get("recorded", 0):
                figures[name] = figure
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
    parser.add_argument("docs", nargs="*", default=DEFAULT_DOCS)
    args = parser.parse_args()

    results_dir = args.results or os.environ.get("FDEM_FIGURES_DIR") or (
        os.path.join(os.path.dirname(os.path.abspath(args.bin)), "figures") if args.bin else os.path.join(ROOT, "build", "figures"))
    producers = parse_producers(args.producers)
    if args.bin and producers:
        run_missing(producers, args.bin, results_dir)
    results = load_results(results_dir)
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
            figure = results.get(name)
            if figure is None:
                problems.append(f"{where}:{line}: {name}: no result in {results_dir} (which test records it?)")
                return match.group(0)
            if producers and (figure["executable"], figure.get("test", "")) not in listed:
                problems.append(f"{where}:{line}: {name} is recorded by {figure['executable']} "
                                f"{figure.get('test')}, which docs_figures_match does not wait for: "
                                "add it to tests/examples/figures.cmake")
            value = figure.get("value")
            if value is None or not math.isfinite(value):
                problems.append(f"{where}:{line}: {name}: the test recorded a non-finite value")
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
                problems.append(f"{where}:{line}: {name}: the docs say {quoted}, the latest result is "
                                f"{rendered} ({figure['executable']} {figure.get('test')}, {value!r})")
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
