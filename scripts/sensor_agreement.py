#!/usr/bin/env python3
"""Compares which sensors read a contact in MuJoCo and in the geometric world.

The planner's nominal observations come from the geometric world (docs/planning.md, "Nominal
observations: the geometric world"); an episode's come from MuJoCo. For each OBJECT/WRT,
`tactex simulate` runs the WRT at the identity with the object's true pose drawn from a
Gaussian prior (the high one by default), once in MuJoCo and once in the geometric world for
each value of its `simulator.simultaneous_contact_m`, and counts the poses whose two worlds
read exactly the same set of sensors, and those where the geometric world reads a fingertip
that MuJoCo does not (the nominal observation then expects a 2 mm reading where the real
one is a pad's 1 cm), or the reverse.

    python3 scripts/sensor_agreement.py --tactex build/apps/tactex/tactex \\
        --wrts box/sweep,tea_box/sweep,box/grasp --poses 15 --seed 11 --values 0,0.001

Prints one line per WRT and value; `--json FILE` writes the counts.
"""
import argparse
import json
import random
import subprocess
import sys

HIGH_PRIOR = (0.05, 0.05, 30.0)  # experiment::Uncertainty::High(): m, m, degrees


def sensors(tactex, obj, wrt, pose, world, extra=()):
    """The sensors that read a contact, or None when the WRT is infeasible there."""
    done = subprocess.run(
        [tactex, "simulate", "--object", obj, "--wrt", wrt, "--true-pose",
         "%.5f,%.5f,%.3f" % pose, "--at", "0,0,0", "--world", world, "--seed", "3",
         "--json", "-", *extra], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("tactex simulate failed: " + done.stderr.strip())
    result = json.loads(done.stdout)
    if not result.get("feasible", True):
        return None
    return frozenset(c["sensor"] for m in result["motions"] for c in m["contacts"])


def tips(names):
    return {name for name in names if "tip" in name}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tactex", default="build/apps/tactex/tactex")
    parser.add_argument("--wrts", required=True, help="OBJECT/WRT,... to compare")
    parser.add_argument("--poses", type=int, default=15, help="true poses per WRT")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--values", default="0.001",
                        help="simultaneous_contact_m values (metres) of the geometric world")
    parser.add_argument("--json", help="write the counts to this file")
    args = parser.parse_args()
    if args.poses < 1:
        sys.exit("--poses must be >= 1, got %d" % args.poses)
    values = [float(v) for v in args.values.split(",")]
    counts = {}
    for pair in args.wrts.split(","):
        obj, _, wrt = pair.partition("/")
        if not wrt:
            sys.exit("--wrts: expected OBJECT/WRT, got '%s'" % pair)
        rng = random.Random(args.seed)  # the same poses for every WRT
        row = {"poses": 0}
        for value in values:
            row["%g" % value] = {"same": 0, "nominal_tip_not_real": 0, "real_tip_not_nominal": 0}
        for _ in range(args.poses):
            pose = tuple(rng.gauss(0.0, s) for s in HIGH_PRIOR)
            real = sensors(args.tactex, obj, wrt, pose, "mujoco")
            if real is None:
                continue
            row["poses"] += 1
            for value in values:
                nominal = sensors(args.tactex, obj, wrt, pose, "geometric",
                                  ("--world-option", "simulator.simultaneous_contact_m=%g" % value))
                entry = row["%g" % value]
                entry["same"] += nominal == real
                entry["nominal_tip_not_real"] += bool(tips(nominal or ()) - tips(real))
                entry["real_tip_not_nominal"] += bool(tips(real) - tips(nominal or ()))
        counts[pair] = row
        for value in values:
            entry = row["%g" % value]
            print("%-24s simultaneous %-7g same sensors %3d of %3d, nominal tip not real %3d, "
                  "real tip not nominal %3d" % (pair, value, entry["same"], row["poses"],
                                                entry["nominal_tip_not_real"],
                                                entry["real_tip_not_nominal"]), flush=True)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(counts, out, indent=1)


if __name__ == "__main__":
    main()
