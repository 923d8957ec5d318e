#!/usr/bin/env python3
"""scripts/fit_transition.py recovers a known mixture from synthetic results lines.

Touches are drawn from the transition model's own form, (1 - p) N3(0, sigma_s^2) +
p N3(0, sigma_b^2) in (dx, dy, 0.1 m/rad * dtheta), and written as steps of results lines;
the fit must find p, sigma_s and sigma_b again, and leave out final grasps, re-orientations,
touchless steps and the theta of symmetric objects.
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

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "fit_transition.py")


def trial(rng, p_bump, sigma_stay, sigma_bump, touches, name="box"):
    pose = {"x": 0.0, "y": 0.0, "theta_deg": 0.0}
    steps = []
    for _ in range(touches):
        sigma = sigma_bump if rng.random() < p_bump else sigma_stay
        after = {"x": pose["x"] + rng.gauss(0.0, sigma), "y": pose["y"] + rng.gauss(0.0, sigma),
                 "theta_deg": pose["theta_deg"] + math.degrees(rng.gauss(0.0, sigma) / 0.1)}
        steps.append({"final_grasp": False, "wrt": "grasp", "num_contacts": 2, "felt": False,
                      "object_after": after})
        pose = after
    # Steps the fit must leave out: none of them moves the object in a way it should learn.
    far = {"x": pose["x"] + 0.05, "y": pose["y"], "theta_deg": pose["theta_deg"]}
    steps.append({"final_grasp": False, "wrt": "reorient", "num_contacts": 1, "object_after": far})
    steps.append({"final_grasp": False, "wrt": "sweep", "num_contacts": 0, "felt": False,
                  "object_after": {**far, "x": far["x"] + 0.05}})
    steps.append({"final_grasp": True, "wrt": "grasp", "num_contacts": 3,
                  "object_after": {**far, "y": far["y"] + 0.1}})
    return {"object": name, "true_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0.0}, "steps": steps}


class FitTransitionTest(unittest.TestCase):
    def run_fit(self, trials):
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "results.jsonl")
            with open(path, "w") as out:
                for t in trials:
                    out.write(json.dumps(t) + "\n")
            return subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True)

    def test_recovers_the_mixture_it_was_drawn_from(self):
        rng = random.Random(7)
        trials = [trial(rng, 0.2, 0.0003, 0.003, 10) for _ in range(300)]
        done = self.run_fit(trials)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("touches: 3000", done.stdout)
        fitted = re.search(r"p_bump ([\d.]+), sigma_stay_m ([\d.]+), sigma_bump_m ([\d.]+)",
                           done.stdout)
        self.assertIsNotNone(fitted, done.stdout)
        p_bump, sigma_stay, sigma_bump = (float(v) for v in fitted.groups())
        self.assertAlmostEqual(p_bump, 0.2, delta=0.03)
        self.assertAlmostEqual(sigma_stay, 0.0003, delta=0.00003)
        self.assertAlmostEqual(sigma_bump, 0.003, delta=0.0003)

    def test_too_few_touches_is_an_error(self):
        done = self.run_fit([trial(random.Random(1), 0.2, 0.0003, 0.003, 3)])
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("3 touches; at least 10 are needed", done.stderr)


if __name__ == "__main__":
    unittest.main()
