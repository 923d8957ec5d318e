#!/usr/bin/env python3
"""Counts, per object, which WRTs pushed the object in the failed episodes of a results file.

    python3 scripts/pushes_by_wrt.py results/all/results.jsonl fig5 rrg-info

A push is an action after which the simulator's pose of the object (each step's
"object_after") is more than 5 mm or 3 degrees from where it was before the action: the
threshold of "object moved" in `tactex report` (docs/report.md), which measures from the
starting pose, so a drift of small pushes counts there and not here. Final grasps, which
lift the object, are not counted. Prints one line per object: the failed episodes, the pushes
by WRT, and the largest push (mm, degrees).
"""
import collections
import json
import math
import sys


def main(path, suite, strategy):
    failed = collections.Counter()
    pushes = collections.defaultdict(collections.Counter)
    largest = collections.defaultdict(lambda: (0.0, 0.0))
    with open(path) as lines:
        for text in lines:
            if not text.endswith("}\n"):
                continue  # a torn last line
            line = json.loads(text)
            if line["suite"] != suite or line["trial"].get("strategy") != strategy:
                continue
            if line["outcome"]["success"]:
                continue
            name = line["object"]
            failed[name] += 1
            before = line["true_pose"]
            steps = line["steps"]
            if steps and steps[-1]["final_grasp"]:
                steps = steps[:-1]
            for step in steps:
                after = step["object_after"]
                moved_mm = 1000 * math.hypot(after["x"] - before["x"], after["y"] - before["y"])
                turned = abs((after["theta_deg"] - before["theta_deg"] + 180) % 360 - 180)
                if moved_mm > 5 or turned > 3:
                    pushes[name][step["wrt"]] += 1
                    largest[name] = max(largest[name], (moved_mm, turned))
                before = after
    for name in sorted(failed):
        by_wrt = ", ".join(f"{wrt} {n}" for wrt, n in pushes[name].most_common())
        mm, deg = largest[name]
        print(f"{name}: {failed[name]} failed; pushes: {by_wrt or 'none'}; "
              f"largest {mm:.0f} mm, {deg:.0f} deg")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: pushes_by_wrt.py RESULTS.jsonl SUITE STRATEGY")
    main(*sys.argv[1:])
