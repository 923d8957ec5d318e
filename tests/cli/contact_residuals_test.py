#!/usr/bin/env python3
"""scripts/contact_residuals.py fits a known mixture from a saved readings file.

Readings are drawn from the fitted form itself: d_l half-normal, d_n a half-normal mixed with
a uniform angle on [0, pi]. The fit must find sigma and w again; and a file of no readings of a
kind must not break it.
"""
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "contact_residuals.py")


def reading(rng, sigma_l, sigma_n, w):
    angle = rng.uniform(0.0, math.pi) if rng.random() < w else abs(rng.gauss(0.0, sigma_n))
    return {"kind": "fingertip", "object": "box", "wrt": "grasp", "sensor": "f1_tip_site",
            "motion": "finger1", "distance_m": abs(rng.gauss(0.0, sigma_l)),
            "normal_error_rad": angle}


class ContactResidualsTest(unittest.TestCase):
    def run_script(self, readings):
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "readings.json")
            with open(path, "w") as out:
                json.dump(readings, out)
            return subprocess.run([sys.executable, SCRIPT, "--readings", path],
                                  capture_output=True, text=True)

    def test_recovers_sigma_and_the_outlier_weight(self):
        rng = random.Random(3)
        done = self.run_script([reading(rng, 0.003, math.radians(12.0), 0.25)
                                for _ in range(4000)])
        self.assertEqual(done.returncode, 0, done.stderr)
        fit = re.search(r"fit fingertip d_l: sigma ([\d.]+) mm, w ([\d.]+); "
                        r"d_n: sigma ([\d.]+) deg, w ([\d.]+)", done.stdout)
        self.assertIsNotNone(fit, done.stdout)
        sigma_l, w_l, sigma_n, w_n = (float(v) for v in fit.groups())
        self.assertAlmostEqual(sigma_l, 3.0, delta=0.15)
        self.assertLess(w_l, 0.02)
        self.assertAlmostEqual(sigma_n, 12.0, delta=0.8)
        self.assertAlmostEqual(w_n, 0.25, delta=0.03)

    def test_a_gaussian_normal_has_no_outliers(self):
        rng = random.Random(4)
        done = self.run_script([reading(rng, 0.002, math.radians(20.0), 0.0)
                                for _ in range(3000)])
        self.assertEqual(done.returncode, 0, done.stderr)
        w_n = float(re.search(r"d_n: sigma [\d.]+ deg, w ([\d.]+)", done.stdout).group(1))
        self.assertLess(w_n, 0.03)
        self.assertIn("pad                      no readings", done.stdout)


if __name__ == "__main__":
    unittest.main()
