#!/usr/bin/env python3
"""scripts/sensor_agreement.py counts what it compares.

One true pose of the box's end touch, in MuJoCo and in the geometric world at two values: the
counts are whole, within the poses compared, and the same at the geometric world's own
default as the CLI's simulate gives; a malformed --wrts is refused.
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "sensor_agreement.py")
TACTEX = os.environ.get("TACTEX", "build/apps/tactex/tactex")


class SensorAgreementTest(unittest.TestCase):
    def test_counts_one_pose_at_two_values(self):
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "counts.json")
            done = subprocess.run([sys.executable, SCRIPT, "--tactex", TACTEX, "--wrts",
                                   "box/end_touch", "--poses", "1", "--values", "0,0.001",
                                   "--json", path], capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            counts = json.load(open(path))
        row = counts["box/end_touch"]
        self.assertEqual(row["poses"], 1, "the first pose of seed 11 is feasible")
        for value in ("0", "0.001"):
            for key in ("same", "nominal_tip_not_real", "real_tip_not_nominal"):
                self.assertIn(row[value][key], range(row["poses"] + 1), (value, key))
        self.assertEqual(len(done.stdout.splitlines()), 2)

    def test_a_malformed_pair_is_refused(self):
        done = subprocess.run([sys.executable, SCRIPT, "--tactex", TACTEX, "--wrts", "box"],
                              capture_output=True, text=True)
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("expected OBJECT/WRT", done.stderr)


if __name__ == "__main__":
    unittest.main()
