#!/usr/bin/env python3
"""figures.py's study markers (study.<study>.<case>.<field>) against a study results file made here:
--check names a stale and a null figure and exits 1, --update rewrites the values from the file,
then --check passes; a true/false is written yes/no, the context's load average at the start is
load_avg_1, list items go by their index, and a study file is not read as a benchmark's.

    python3 tests/docs/test_figures.py      (exit 0 when every check passes)
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

FIGURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures.py")

STUDY = {
    "context": {"date": "2026-12-25T10:00:00Z", "commit": "abc123", "load_avg": [1.5, 1.0, 0.5],
                "load_avg_end": 2.25},
    "cases": {
        "0.3mm": {"cone": {"found": True, "angle_deg": 33.04, "triangles": 7},
                  "run": {"elements": 16555, "wall_seconds": 20.4}},
        "10m_per_s": {"cone": {"found": False, "angle_deg": None},
                      "cracks": {"per_ply": {"plate": {"radial": {
                          "model_count": 1, "cracks": [{"azimuth_deg": 42.18, "r_min": 0.00133}]}}}}},
    },
}

DOC = """| case | found | angle | tetrahedra |
|---|---|---|---|
| 0.3 mm | <!-- fig study.demo.0.3mm.cone.found %s -->no<!-- /fig --> | <!-- fig study.demo.0.3mm.cone.angle_deg %.1f -->30.0<!-- /fig -->° | <!-- fig study.demo.0.3mm.run.elements %d -->16555<!-- /fig --> |

At 10 m/s: <!-- fig study.demo.10m_per_s.cracks.per_ply.plate.radial.model_count %d -->1<!-- /fig --> crack at
<!-- fig study.demo.10m_per_s.cracks.per_ply.plate.radial.cracks.0.azimuth_deg %.0f -->0<!-- /fig -->°, from
r = <!-- fig study.demo.10m_per_s.cracks.per_ply.plate.radial.cracks.0.r_min 1e3*%.1f -->1.3<!-- /fig --> mm;
run <!-- fig study.demo.context.date %.10s -->2026-12-25<!-- /fig --> at load
<!-- fig study.demo.context.load_avg_1 %.1f -->1.5<!-- /fig -->, <!-- fig study.demo.context.load_avg_end %.2f -->2.25<!-- /fig --> at the end.
"""


class StudyMarkers(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.results = os.path.join(self.dir.name, "results")
        self.tests = os.path.join(self.dir.name, "figures")
        os.makedirs(self.results)
        os.makedirs(self.tests)
        with open(os.path.join(self.results, "study_demo.json"), "w", encoding="utf-8") as f:
            json.dump(STUDY, f)
        self.doc = os.path.join(self.dir.name, "doc.md")
        with open(self.doc, "w", encoding="utf-8") as f:
            f.write(DOC)

    def tearDown(self):
        self.dir.cleanup()

    def figures(self, mode, doc=None):
        return subprocess.run([sys.executable, FIGURES, mode, "--results", self.tests,
                               "--bench-results", self.results, doc or self.doc],
                              capture_output=True, text=True)

    def test_check_update_check(self):
        check = self.figures("--check")
        self.assertEqual(check.returncode, 1, check.stdout)
        self.assertIn("study.demo.0.3mm.cone.found: the docs say no, the latest result is yes", check.stdout)
        self.assertIn("study.demo.0.3mm.cone.angle_deg: the docs say 30.0, the latest result is 33.0",
                      check.stdout)
        self.assertIn("cracks.0.azimuth_deg: the docs say 0, the latest result is 42", check.stdout)
        self.assertIn("3 differ or have no result", check.stdout)
        self.assertIn("study_demo.json, case 0.3mm, 33.04)", check.stdout)
        update = self.figures("--update")
        self.assertEqual(update.returncode, 0, update.stdout)
        with open(self.doc, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("0.3mm.cone.found %s -->yes<!-- /fig -->", text)
        self.assertIn("0.3mm.cone.angle_deg %.1f -->33.0<!-- /fig -->", text)
        self.assertIn("azimuth_deg %.0f -->42<!-- /fig -->", text)
        again = self.figures("--check")
        self.assertEqual(again.returncode, 0, again.stdout)
        self.assertIn("9 marked figures with results; 0 differ", again.stdout)

    def test_null_and_missing_figures_are_named(self):
        doc = os.path.join(self.dir.name, "bad.md")
        with open(doc, "w", encoding="utf-8") as f:
            f.write("<!-- fig study.demo.10m_per_s.cone.angle_deg %.1f -->1.0<!-- /fig -->\n"
                    "<!-- fig study.demo.0.2mm.cone.angle_deg %.1f -->1.0<!-- /fig -->\n"
                    "<!-- fig bench.study_demo.context.commit %s -->abc123<!-- /fig -->\n")
        check = self.figures("--check", doc)
        self.assertEqual(check.returncode, 1, check.stdout)
        self.assertIn("study.demo.10m_per_s.cone.angle_deg: null in", check.stdout)
        self.assertIn("study.demo.0.2mm.cone.angle_deg: no such study figure", check.stdout)
        self.assertIn("run tests/examples/run_studies.sh", check.stdout)
        # A study's file is no benchmark's.
        self.assertIn("bench.study_demo.context.commit: no such benchmark figure", check.stdout)


if __name__ == "__main__":
    unittest.main()
