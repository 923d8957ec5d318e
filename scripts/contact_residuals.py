#!/usr/bin/env python3
"""Measures how far the simulator's contact readings are from what the contact model expects.

For every goal and information WRT of each object, `tactex simulate` runs it in MuJoCo with
the object's true pose drawn from a Gaussian prior around the aim (the high prior by default,
cut at 3 sigma), and reports for each tactile reading its distance to the object's surface
and its normal's error at the true pose after the step: the d_l and d_n of the observation
model's contact factor (docs/estimation.md, "Observation model"). Their spread, against the
model's sigma_l and sigma_n, says how much of a reading's error the model must allow for.

    python3 scripts/contact_residuals.py --tactex build/apps/tactex/tactex --aims 40 --seed 5

Prints, per sensor kind (fingertip, pad): the number of readings, quantiles of d_l and d_n,
sqrt(mean(d^2)) (the maximum-likelihood sigma of a zero-mean Gaussian of d), and how many
readings lie beyond 3 sigma for a few candidate sigmas; then the same per object; then, per
kind, the maximum-likelihood (sigma, w) of a half-normal mixed with a uniform outlier,
(1 - w) HalfNormal(d; sigma) + w / D on [0, D] (D: 2 cm for d_l, pi for d_n), fitted by EM:
the form of ObservationModelConfig's fingertip normal term.
`--json FILE` writes every reading; `--readings FILE` summarizes and fits such a file
without simulating.
"""
import argparse
import concurrent.futures
import json
import math
import random
import subprocess
import sys

HIGH_PRIOR = (0.05, 0.05, 30.0)  # experiment::Uncertainty::High(): m, m, degrees


def draw_error(rng, sigmas):
    """A pose error from the Gaussian prior, each axis cut at 3 sigma."""
    error = []
    for sigma in sigmas:
        while True:
            value = rng.gauss(0.0, sigma)
            if abs(value) <= 3.0 * sigma:
                error.append(value)
                break
    return error


def simulate(tactex, name, wrt, pose, seed):
    text = ",".join(f"{v:.6f}" for v in pose)
    done = subprocess.run([tactex, "simulate", "--object", name, "--wrt", wrt, "--true-pose",
                           text, "--at", "0,0,0", "--seed", str(seed), "--json", "-"],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        sys.exit(f"tactex simulate --object {name} --wrt {wrt} failed: {done.stderr.strip()}")
    result = json.loads(done.stdout)
    if not result["feasible"]:
        return []
    return [dict(reading, object=name, wrt=wrt) for reading in result["contact_residuals"]]


def quantile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def summarize(label, readings, candidates_mm):
    distances = [1000 * r["distance_m"] for r in readings]
    if not distances:
        return f"{label:<24} no readings"
    rms = math.sqrt(sum(d * d for d in distances) / len(distances))
    beyond = " ".join(f"{sum(d > 3 * s for d in distances)}@{s:g}"
                      for s in candidates_mm)
    line = (f"{label:<24} n={len(distances):<5} d_l median {quantile(distances, 0.5):5.2f} "
            f"p90 {quantile(distances, 0.9):5.2f} p99 {quantile(distances, 0.99):6.2f} "
            f"max {max(distances):6.2f} rms {rms:5.2f} mm; beyond 3 sigma {beyond}")
    angles = [math.degrees(r["normal_error_rad"]) for r in readings if r["kind"] == "fingertip"]
    if angles:
        angle_rms = math.sqrt(sum(a * a for a in angles) / len(angles))
        line += (f"; d_n median {quantile(angles, 0.5):4.1f} p90 {quantile(angles, 0.9):5.1f} "
                 f"rms {angle_rms:5.1f} deg")
    return line


def half_normal(d, sigma):
    return 2.0 / (math.sqrt(2.0 * math.pi) * sigma) * math.exp(-d * d / (2.0 * sigma * sigma))


def fit_with_outliers(values, support, sigma=None, w=0.1, iterations=500):
    """EM for (sigma, w) of (1 - w) HalfNormal(d; sigma) + w / support on [0, support]."""
    if sigma is None:
        sigma = math.sqrt(sum(d * d for d in values) / len(values))
    for _ in range(iterations):
        inlier = []
        for d in values:
            g = (1.0 - w) * half_normal(d, sigma)
            inlier.append(g / (g + w / support))
        kept = sum(inlier)
        last = (sigma, w)
        w = 1.0 - kept / len(values)
        sigma = math.sqrt(sum(r * d * d for r, d in zip(inlier, values)) / kept)
        if abs(sigma - last[0]) < 1e-6 * sigma and abs(w - last[1]) < 1e-6:
            break
    return sigma, w


def print_fits(readings):
    for kind in ("fingertip", "pad"):
        of_kind = [r for r in readings if r["kind"] == kind]
        if not of_kind:
            continue
        sigma, w = fit_with_outliers([r["distance_m"] for r in of_kind], 0.02)
        line = f"fit {kind:<9} d_l: sigma {1000 * sigma:.2f} mm, w {w:.3f}"
        if kind == "fingertip":
            sigma, w = fit_with_outliers([r["normal_error_rad"] for r in of_kind], math.pi)
            line += f"; d_n: sigma {math.degrees(sigma):.1f} deg, w {w:.3f}"
        print(line)


def print_summary(readings, names):
    for kind, candidates in (("fingertip", (2, 3, 4, 5)), ("pad", (5, 7.5, 10))):
        of_kind = [r for r in readings if r["kind"] == kind]
        print(summarize(kind, of_kind, candidates))
        for name in names:
            print(summarize(f"  {name}", [r for r in of_kind if r["object"] == name], candidates))
    print_fits(readings)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tactex", default="build/apps/tactex/tactex")
    parser.add_argument("--objects", help="comma-separated; default every shipped object")
    parser.add_argument("--aims", type=int, default=40, help="true poses per WRT")
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--sigmas", default=",".join(str(s) for s in HIGH_PRIOR),
                        help="the prior's sigma_x, sigma_y (m) and sigma_theta (deg)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", help="write every reading to this file")
    parser.add_argument("--readings", help="summarize and fit this --json file; no simulation")
    args = parser.parse_args()
    if args.readings:
        with open(args.readings) as saved:
            readings = json.load(saved)
        print(f"{len(readings)} tactile readings from {args.readings}")
        print_summary(readings, sorted({r["object"] for r in readings}))
        return
    sigmas = [float(v) for v in args.sigmas.split(",")]
    if len(sigmas) != 3 or args.aims < 1:
        sys.exit("--sigmas takes three numbers and --aims at least 1")
    sigmas[2] = math.radians(sigmas[2])

    listed = json.loads(subprocess.run([args.tactex, "objects", "--json", "-"],
                                       capture_output=True, text=True, check=True).stdout)
    wanted = args.objects.split(",") if args.objects else [o["name"] for o in listed]
    unknown = set(wanted) - {o["name"] for o in listed}
    if unknown:
        sys.exit(f"unknown object(s): {', '.join(sorted(unknown))}")
    rng = random.Random(args.seed)
    runs = []
    for entry in listed:
        if entry["name"] not in wanted:
            continue
        for wrt in entry["wrts"]:
            if wrt["kind"] == "reorient":
                continue
            for _ in range(args.aims):
                x, y, theta = draw_error(rng, sigmas)
                runs.append((entry["name"], wrt["name"], (x, y, math.degrees(theta)),
                             rng.randrange(1, 1 << 31)))
    readings = []
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for result in pool.map(lambda run: simulate(args.tactex, *run), runs):
            readings.extend(result)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(readings, out)

    print(f"{len(runs)} simulated WRTs, {len(readings)} tactile readings "
          f"(true poses from sigmas {args.sigmas} around the aim, seed {args.seed})")
    print_summary(readings, wanted)


if __name__ == "__main__":
    main()
