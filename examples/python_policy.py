#!/usr/bin/env python3
"""A tactile-localization policy written in Python, driving tactex's C++ filter and world.

The policy is a one-step lookahead of its own (not one of tactex's strategies): before each
action it asks, for every WRT of the object, "if I executed this now, how risky would the
final grasp be afterwards?", and answers by imagining the action. It draws a few poses from
the current belief, executes the WRT in a geometric world with the object at each drawn pose
(tactex's fast world, used here as the policy's model of what the sensors would feel), runs
the C++ filter on each imagined observation, and averages the C++ risk of the posteriors. It
executes the WRT with the least expected risk (plus a small cost per action) in the real
world, updates the belief with the filter, and makes the final grasp once the risk right
after a goal WRT is below 1 - target success, or at the action limit.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_policy.py --object box
    PYTHONPATH=build/python /usr/bin/python3 examples/python_policy.py --object box --world mujoco

ctest runs it on the box in the geometric world (python_example_policy). docs/python.md
walks through it.
"""

import argparse
import sys

import numpy as np

import tactex


def draw_poses(belief, count, rng):
    """`count` canonical poses drawn from the belief's cells by their probabilities."""
    poses, probabilities = belief.cells(threshold=1e-9)
    picks = rng.choice(len(probabilities), size=count, p=probabilities / probabilities.sum())
    return [tactex.Pose(x=x, y=y, theta_deg=t) for x, y, t in poses[picks]]


def expected_risk(task, filt, imagine, belief, wrt, at, samples, rng):
    """The mean C++ risk after executing `wrt` at `at`, over poses drawn from the belief."""
    risks = []
    for pose in draw_poses(belief, samples, rng):
        world = task.world(pose, config=imagine, seed=int(rng.integers(1 << 31)))
        observation = world.execute(wrt, at=at)
        if not observation.feasible:
            return float("inf")
        posterior = filt.update(belief, wrt=wrt, at=at, observation=observation).belief
        risks.append(task.risk(posterior))
    return float(np.mean(risks))


def choose(task, filt, imagine, belief, samples, cost_weight, rng):
    """The WRT (name) of least expected risk plus cost_weight × its cost."""
    at = task.aim(belief)
    scores = {}
    for wrt in task.object.wrts:
        if wrt.kind == "reorient":
            continue  # Turning the object is not this policy's business.
        risk = expected_risk(task, filt, imagine, belief, wrt.name, at, samples, rng)
        scores[wrt.name] = risk + cost_weight * wrt.cost
    return min(scores, key=scores.get), at, scores


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--object", default="box")
    parser.add_argument("--uncertainty", default="low", help="low, high or SX_CM,SY_CM,STHETA_DEG")
    parser.add_argument("--world", default="geometric", choices=["geometric", "mujoco"])
    parser.add_argument("--target-success", type=float, default=0.9)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--samples", type=int, default=3, help="imagined poses per WRT")
    parser.add_argument("--cost-weight", type=float, default=0.01)
    parser.add_argument("--max-actions", type=int, default=10)
    parser.add_argument("--path", action="append", default=[], help="a folder of objects")
    parser.add_argument("--expect-success", action="store_true",
                        help="exit 1 unless the final grasp is in the goal region")
    args = parser.parse_args()

    task = tactex.Task(args.object, paths=args.path)
    config = tactex.EpisodeConfig(uncertainty=args.uncertainty, world=args.world,
                                  target_success=args.target_success, seed=args.seed)
    # The policy imagines actions in the geometric world, whatever world it acts in.
    imagine = tactex.EpisodeConfig(uncertainty=args.uncertainty, world="geometric")
    filt = task.filter(config)
    rng = np.random.default_rng(args.seed)

    belief = tactex.prior_belief(config)
    sigma = config.uncertainty
    true_pose = tactex.Pose(x=rng.normal(0, sigma.sigma_x), y=rng.normal(0, sigma.sigma_y),
                            theta_deg=rng.normal(0, sigma.sigma_theta_deg))
    world = task.world(true_pose, config=config)
    threshold = 1 - args.target_success
    goal = task.object.goal_wrt
    print(f"{task.object.name} in the {world.kind} world, truly at {true_pose}; "
          f"grasp once the risk after '{goal}' is below {threshold:.2f}")
    print(f"{'step':<5}{'wrt':<14}{'contacts':>9}{'risk':>8}{'entropy':>9}   expected risk per WRT")

    actions, last = 0, None
    while True:
        risk = task.risk(belief)
        if actions == args.max_actions - 1 or (last == goal and risk < threshold):
            break
        wrt, at, scores = choose(task, filt, imagine, belief, args.samples, args.cost_weight,
                                 rng)
        observation = world.execute(wrt, at=at)
        update = filt.update(belief, wrt=wrt, at=at, observation=observation)
        belief, last = update.belief, wrt
        actions += 1
        shown = ", ".join(f"{name} {value:.3f}" for name, value in scores.items())
        print(f"{actions:<5}{wrt:<14}{observation.num_contacts:>9}{task.risk(belief):>8.3f}"
              f"{belief.entropy:>9.2f}   {shown}")

    at = task.aim(belief)
    grasp = world.grasp_and_lift(at=at)
    print(f"final grasp at {at} with risk {task.risk(belief):.3f}: "
          f"{'inside' if grasp.in_goal else 'outside'} the goal region, "
          f"{'lifted' if grasp.lifted else 'not lifted'}, {actions + 1} actions")
    print("SUCCESS" if grasp.in_goal else "FAILURE")
    if args.expect_success and not grasp.in_goal:
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except tactex.Error as error:  # Bad input: one line, as the CLI prints it.
        print(f"python_policy: {error}", file=sys.stderr)
        sys.exit(2)
