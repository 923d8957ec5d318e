#!/usr/bin/env python3
"""Fits the transition model's p_bump, sigma_stay_m and sigma_bump_m to measured motion.

Reads the results.jsonl files of `tactex experiment` runs in MuJoCo and takes, for every
goal or information WRT that made contact (or was felt at the wrist), how far the object's
true pose moved across the step: v = (dx, dy, metres_per_radian * dtheta), dtheta = 0 for
rotationally symmetric objects. A two-component zero-mean isotropic Gaussian mixture is fitted
to the v by expectation-maximization, as TransitionModelConfig's "stayed" and "bumped"
components (docs/estimation.md, "How p_b, sigma_s and sigma_b were fitted").

    scripts/fit_transition.py results/fig5/results.jsonl [more.jsonl ...] [--symmetric can,bottle]
"""
import argparse
import json
import math
import sys

METRES_PER_RADIAN = 0.1  # TransitionModelConfig::metres_per_radian


def touches(paths, symmetric):
    """Squared d_p of every touch of a goal or information WRT, in m^2."""
    squared = []
    for path in paths:
        with open(path) as lines:
            for line in lines:
                trial = json.loads(line)
                before = trial["true_pose"]
                for step in trial["steps"]:
                    if step["final_grasp"]:
                        continue
                    after = step["object_after"]
                    touched = step["num_contacts"] > 0 or step.get("felt", False)
                    if touched and "reorient" not in step["wrt"]:
                        turn = (after["theta_deg"] - before["theta_deg"] + 180.0) % 360.0 - 180.0
                        if trial["object"] in symmetric:
                            turn = 0.0
                        squared.append((after["x"] - before["x"]) ** 2 +
                                       (after["y"] - before["y"]) ** 2 +
                                       (METRES_PER_RADIAN * math.radians(turn)) ** 2)
                    before = after
    return squared


def log_density(r2, sigma):
    """log N3(v; 0, sigma^2 I) at |v|^2 = r2."""
    return -1.5 * math.log(2.0 * math.pi * sigma * sigma) - r2 / (2.0 * sigma * sigma)


def log_likelihood(r2s, p_bump, sigma_stay, sigma_bump):
    total = 0.0
    for r2 in r2s:
        stay = math.log(1.0 - p_bump) + log_density(r2, sigma_stay)
        bump = math.log(p_bump) + log_density(r2, sigma_bump)
        top = max(stay, bump)
        total += top + math.log(math.exp(stay - top) + math.exp(bump - top))
    return total


def fit(r2s, p_bump=0.2, sigma_stay=0.002, sigma_bump=0.01, iterations=500):
    n = len(r2s)
    for _ in range(iterations):
        bumped = []
        for r2 in r2s:
            stay = math.log(1.0 - p_bump) + log_density(r2, sigma_stay)
            bump = math.log(p_bump) + log_density(r2, sigma_bump)
            bumped.append(1.0 / (1.0 + math.exp(stay - bump)))
        mass = sum(bumped)
        p_bump = mass / n
        sigma_stay = math.sqrt(sum((1.0 - w) * r2 for w, r2 in zip(bumped, r2s)) / (3.0 * (n - mass)))
        sigma_bump = math.sqrt(sum(w * r2 for w, r2 in zip(bumped, r2s)) / (3.0 * mass))
    return p_bump, sigma_stay, sigma_bump


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", help="results.jsonl files of tactex experiment")
    parser.add_argument("--symmetric", default="can,bottle",
                        help="objects whose theta is not tracked (tactex objects --json)")
    args = parser.parse_args()
    r2s = touches(args.results, set(args.symmetric.split(",")))
    if len(r2s) < 10:
        sys.exit(f"fit_transition: {len(r2s)} touches; at least 10 are needed")
    p_bump, sigma_stay, sigma_bump = fit(r2s)
    print(f"touches: {len(r2s)}")
    print(f"fitted: p_bump {p_bump:.3f}, sigma_stay_m {sigma_stay:.5f}, sigma_bump_m {sigma_bump:.5f}"
          f" (log-likelihood {log_likelihood(r2s, p_bump, sigma_stay, sigma_bump):.0f})")
    for limit_mm in (1, 2, 5, 10):
        count = sum(math.sqrt(r2) > limit_mm / 1000.0 for r2 in r2s)
        print(f"d_p > {limit_mm} mm: {count} ({100.0 * count / len(r2s):.1f}%)")


if __name__ == "__main__":
    main()
