"""Tests of the Python module `tactex` (python/, docs/python.md), run by ctest as
python_tests on the interpreter the module was built for:

    PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python -v

Geometric worlds and one short MuJoCo action, so the whole file runs in seconds once the
objects' distance fields are cached (TACTEX_CACHE_DIR).
"""

import json
import math
import os
import pathlib
import shutil
import tempfile
import unittest

import numpy as np

import tactex

DATA = pathlib.Path(__file__).resolve().parents[2] / "data"


def user_box(root, name="mybox"):
    """The shipped box copied into `root` under another name: a user's --path folder."""
    folder = pathlib.Path(root) / name
    shutil.copytree(DATA / "objects" / "box", folder)
    yaml = folder / "object.yaml"
    yaml.write_text(yaml.read_text().replace("name: box", f"name: {name}", 1))
    return folder


class ObjectLibraryTest(unittest.TestCase):
    def test_lists_the_shipped_objects_and_loads_one(self):
        library = tactex.ObjectLibrary()
        self.assertIn("power_drill", library.names)
        drill = library.load("power_drill")
        self.assertEqual(drill.name, "power_drill")
        self.assertFalse(drill.symmetric)
        self.assertEqual(len(drill.wrts), 5)
        self.assertIn(drill.goal_wrt, [w.name for w in drill.wrts])
        self.assertEqual(drill.find_wrt(drill.goal_wrt).kind, "goal")
        self.assertIn("Object(name='power_drill'", repr(drill))

    def test_unknown_object_raises_the_library_message(self):
        with self.assertRaises(tactex.Error) as caught:
            tactex.ObjectLibrary().load("nope")
        self.assertRegex(str(caught.exception), r"^unknown object 'nope'; valid: bottle, box, ")
        self.assertIsInstance(caught.exception, ValueError)

    def test_path_folders_add_user_objects(self):
        with tempfile.TemporaryDirectory() as root:
            user_box(root)
            library = tactex.ObjectLibrary(paths=[root])
            self.assertIn("mybox", library.names)
            self.assertIn("box", library.names)
            self.assertEqual(library.load("mybox").goal_wrt, "grasp")

    def test_a_path_that_is_not_a_folder_is_refused(self):
        with self.assertRaisesRegex(tactex.Error, r"^object library: '/no/such' is not a folder$"):
            tactex.ObjectLibrary(paths=["/no/such"])

    def test_malformed_yaml_raises_naming_the_file(self):
        with tempfile.TemporaryDirectory() as root:
            folder = user_box(root)
            with open(folder / "object.yaml", "a") as yaml:
                yaml.write("mass_kg: 0.3\n\tbroken: [\n")
            with self.assertRaises(tactex.Error) as caught:
                tactex.ObjectLibrary(paths=[root]).load("mybox")
            message = str(caught.exception)
            self.assertIn("object.yaml", message)
            self.assertNotIn("\n", message)


class PoseAndConfigTest(unittest.TestCase):
    def test_pose_is_metres_and_degrees(self):
        pose = tactex.Pose(x=0.02, y=-0.01, theta_deg=90)
        self.assertAlmostEqual(pose.theta_rad, math.pi / 2)
        self.assertEqual(tuple(pose), (0.02, -0.01, 90.0))
        self.assertEqual(tactex.Pose.parse("0.02,-0.01,90"), pose)
        self.assertEqual(repr(tactex.Pose(x=0.5)), "Pose(x=0.5, y=0.0, theta_deg=0.0)")

    def test_a_bad_pose_text_raises_the_cli_message(self):
        with self.assertRaisesRegex(tactex.Error, r"^pose: expected three numbers X,Y,THETA_DEG, got 2 in '1,2'$"):
            tactex.Pose.parse("1,2")

    def test_config_takes_the_cli_names(self):
        config = tactex.EpisodeConfig(strategy="open-loop", uncertainty="low", world="geometric",
                                      aim="goal-mass", wrist=False, seed=7)
        self.assertEqual(config.strategy, "open-loop")
        self.assertEqual(config.world, "geometric")
        self.assertFalse(config.wrist)
        self.assertAlmostEqual(config.uncertainty.sigma_x, 0.01)
        self.assertAlmostEqual(config.uncertainty.sigma_theta_deg, 3.0)
        self.assertEqual(config.to_dict()["seed"], 7)
        custom = tactex.EpisodeConfig(uncertainty=(2, 3, 10))
        self.assertAlmostEqual(custom.uncertainty.sigma_y, 0.03)

    def test_bad_configs_raise_naming_the_field(self):
        cases = [
            (dict(strategy="nope"), r"^unknown strategy 'nope'; valid: open-loop, rrg-goal"),
            (dict(target_success=1.5), r"^target_success must be in \(0, 1\), got 1\.5$"),
            (dict(uncertainty="medium"), r"^--uncertainty: expected low, high or SX_CM"),
            (dict(uncertainty=(0, 1, 1)), r"^--uncertainty: standard deviations must be > 0"),
            (dict(world="real"), r"^unknown world 'real'"),
            (dict(aim="centre"), r"^unknown aim 'centre'; valid: map, goal-mass, local-mean$"),
            (dict(prior_mean=tactex.Pose(x=float("nan"))), r"^prior_mean must be finite"),
            (dict(world_options={"bogus": 1}), r"^world_options: bogus is not a config field$"),
            (dict(estimator_options={"observation": {"sigma_pad_m": 1}}),
             r"^estimator_options: observation\.sigma_pad_m is not a config field$"),
            (dict(planner_options={"root_max_branches": 0}),
             r"^planner_options: root_max_branches must be >= 1, got 0$"),
        ]
        for kwargs, message in cases:
            with self.subTest(**{k: str(v) for k, v in kwargs.items()}):
                with self.assertRaisesRegex(tactex.Error, message):
                    tactex.EpisodeConfig(**kwargs)

    def test_world_options_reach_the_world(self):
        config = tactex.EpisodeConfig(world_options={"wrist": {"force_threshold_n": 5}})
        self.assertEqual(config.to_dict()["world"]["wrist"]["force_threshold_n"], 5)

    def test_estimator_and_planner_options_reach_their_configs_alone(self):
        config = tactex.EpisodeConfig(
            estimator_options={"observation": {"sigma_pad_location_m": 0.003}},
            planner_options={"reduction": {"max_branches": 8}})
        fields = config.to_dict()
        self.assertEqual(fields["filter"]["observation"]["sigma_pad_location_m"], 0.003)
        self.assertEqual(fields["lookahead"]["reduction"]["max_branches"], 8)
        self.assertEqual(fields["world"], tactex.EpisodeConfig().to_dict()["world"])


class BeliefTest(unittest.TestCase):
    def setUp(self):
        self.config = tactex.EpisodeConfig(uncertainty="low",
                                           prior_mean=tactex.Pose(x=0.01, y=0.0, theta_deg=0))
        self.prior = tactex.prior_belief(self.config)

    def test_prior_is_the_whole_grid_as_an_array(self):
        grid = self.prior.grid
        self.assertEqual(grid.shape, (31, 31, 25))
        p = self.prior.probabilities
        self.assertEqual(p.shape, (31, 31, 25))
        self.assertAlmostEqual(p.sum(), 1.0, places=12)
        # A Gaussian centred on the grid: its mode is the middle cell, at the prior's mean.
        self.assertEqual(np.unravel_index(p.argmax(), p.shape), (15, 15, 12))
        self.assertAlmostEqual(self.prior.map.x, 0.01)
        self.assertAlmostEqual(grid.x[15], 0.01)
        self.assertAlmostEqual(grid.cell_size[0], 0.06 / 31)

    def test_marginals_are_the_array_summed(self):
        p = self.prior.probabilities
        np.testing.assert_allclose(self.prior.marginal("x"), p.sum(axis=(1, 2)), atol=1e-15)
        np.testing.assert_allclose(self.prior.marginal("y"), p.sum(axis=(0, 2)), atol=1e-15)
        np.testing.assert_allclose(self.prior.marginal("theta"), p.sum(axis=(0, 1)), atol=1e-15)
        with self.assertRaisesRegex(tactex.Error, r"^unknown axis 'z'; valid: x, y, theta$"):
            self.prior.marginal("z")

    def test_one_cell_belief_has_its_map_at_that_cell(self):
        # Index order: a mass at [i, j, k] must come back at [i, j, k] and at that cell's pose.
        grid = self.prior.grid
        weights = np.zeros(grid.shape)
        weights[3, 20, 7] = 2.0
        belief = tactex.Belief.from_array(grid, weights)
        self.assertEqual(belief.map, grid.pose(3, 20, 7))
        self.assertAlmostEqual(belief.map.x, grid.x[3])
        self.assertAlmostEqual(belief.map.y, grid.y[20])
        self.assertAlmostEqual(belief.map.theta_deg, grid.theta_deg[7])
        self.assertEqual(belief.probabilities[3, 20, 7], 1.0)
        self.assertEqual(int(belief.marginal("y").argmax()), 20)
        poses, probabilities = belief.cells()
        np.testing.assert_allclose(poses, [[grid.x[3], grid.y[20], grid.theta_deg[7]]])
        np.testing.assert_allclose(probabilities, [1.0])
        self.assertEqual(belief.entropy, 0.0)

    def test_cells_hold_the_mass_the_array_holds(self):
        poses, probabilities = self.prior.cells(threshold=1e-6)
        self.assertEqual(poses.shape, (len(probabilities), 3))
        self.assertEqual(len(probabilities), int((self.prior.probabilities > 1e-6).sum()))

    def test_bad_weights_raise(self):
        grid = self.prior.grid
        with self.assertRaisesRegex(tactex.Error, r"must have the grid's shape \(31, 31, 25\)"):
            tactex.Belief.from_array(grid, np.ones((31, 31)))
        with self.assertRaises(tactex.Error):
            tactex.Belief.from_array(grid, -np.ones(grid.shape))


class TaskTest(unittest.TestCase):
    """The box in the geometric world: the filter, a policy, and whole episodes."""

    @classmethod
    def setUpClass(cls):
        cls.task = tactex.Task("box")
        cls.config = tactex.EpisodeConfig(strategy="rrg-goal", uncertainty="low",
                                          world="geometric", seed=1)
        cls.filter = cls.task.filter(cls.config)

    def test_pinching_the_box_narrows_the_belief_across_it_not_along_it(self):
        prior = tactex.prior_belief(self.config)
        truth = tactex.Pose(x=0.005, y=0.004, theta_deg=2)
        world = self.task.world(truth, config=self.config)
        at = self.task.aim(prior)
        observation = world.execute("grasp", at=at)
        self.assertTrue(observation.feasible)
        self.assertGreater(observation.num_contacts, 0)
        self.assertEqual([m.motion for m in observation.motions],
                         ["arm", "finger1", "finger2", "finger3"])
        update = self.filter.update(prior, wrt="grasp", at=at, observation=observation)
        self.assertTrue(update.applied)
        posterior = update.belief
        self.assertLess(posterior.entropy, prior.entropy)
        # The pinch across the box pins y; x, along its length, stays about as wide.
        self.assertLess(posterior.std[1], 0.5 * prior.std[1])
        self.assertGreater(posterior.std[0], 0.8 * prior.std[0])
        self.assertLess(abs(posterior.map.y - truth.y), 0.003)
        self.assertLess(self.task.risk(posterior), self.task.risk(prior))

    def test_an_action_out_of_reach_is_infeasible_and_changes_nothing(self):
        prior = tactex.prior_belief(self.config)
        world = self.task.world(tactex.Pose(), config=self.config)
        far = tactex.Pose(x=5.0)
        observation = world.execute("grasp", at=far)
        self.assertFalse(observation.feasible)
        self.assertNotEqual(observation.infeasible_reason, "")
        update = self.filter.update(prior, wrt="grasp", at=far, observation=observation)
        self.assertFalse(update.applied)
        np.testing.assert_array_equal(update.belief.probabilities, prior.probabilities)

    def test_bad_input_to_a_world_raises_the_library_message(self):
        with self.assertRaisesRegex(tactex.Error, r"^unknown WRT 'poke' for object 'box'; valid: "):
            self.task.world(tactex.Pose(), config=self.config).execute("poke", at=tactex.Pose())
        with self.assertRaisesRegex(tactex.Error, r"^true pose must be finite, got x=nan"):
            self.task.world(tactex.Pose(x=float("nan")), config=self.config)

    def test_policies_decide_as_the_paper_says(self):
        prior = tactex.prior_belief(self.config)
        first = self.task.policy(self.config).decide(prior)
        self.assertEqual(first.wrt, "grasp")
        self.assertFalse(first.final_grasp)
        self.assertEqual(first.reason, "first_touch")
        self.assertEqual(first.at, self.task.aim(prior))
        # After the goal WRT, a risk above the threshold asks for another touch...
        again = self.task.policy(self.config).decide(prior, actions_taken=1, last=first)
        self.assertEqual(again.reason, "risk_at_or_above_threshold")
        # ...and open-loop grasps at once.
        open_loop = tactex.EpisodeConfig(strategy="open-loop", uncertainty="low",
                                         world="geometric")
        grasp = self.task.policy(open_loop).decide(prior)
        self.assertTrue(grasp.final_grasp)
        self.assertEqual(grasp.reason, "open_loop")

    def test_an_episode_is_reproducible_and_its_json_agrees(self):
        first = self.task.run_episode(self.config)
        second = self.task.run_episode(self.config)
        self.assertGreaterEqual(len(first.steps), 2)
        self.assertTrue(first.steps[-1].final_grasp)
        self.assertEqual(first.true_pose, second.true_pose)
        self.assertEqual([(s.wrt, s.at, s.risk) for s in first.steps],
                         [(s.wrt, s.at, s.risk) for s in second.steps])
        episode = first.to_json()
        self.assertEqual(episode["object"], "box")
        self.assertEqual(episode["outcome"]["success"], first.success)
        self.assertEqual(len(episode["steps"]), len(first.steps))
        self.assertIn("EpisodeResult(object='box'", repr(first))

    def test_objects_of_path_folders_run_too(self):
        with tempfile.TemporaryDirectory() as root:
            user_box(root)
            task = tactex.Task("mybox", paths=[root])
            self.assertEqual(task.object.name, "mybox")
            self.assertTrue(task.sdf_from_cache)  # the same mesh as the box's, cached above


class MujocoTest(unittest.TestCase):
    def test_one_grasp_of_the_can_in_mujoco_touches_it(self):
        task = tactex.Task("can")
        config = tactex.EpisodeConfig(world="mujoco", seed=2)
        world = task.world(tactex.Pose(), config=config)
        self.assertEqual(world.kind, "mujoco")
        grasp = world.grasp_and_lift(at=tactex.Pose())
        self.assertTrue(grasp.observation.feasible)
        self.assertGreater(grasp.observation.num_contacts, 0)
        self.assertTrue(grasp.in_goal)
        self.assertTrue(grasp.lifted)
        names = task.sensor_names
        for reading in grasp.observation.contacts:
            self.assertIn(reading.kind, ("fingertip", "pad"))
            self.assertEqual(reading.location.shape, (3,))
            self.assertLess(reading.sensor, len(names))


class ResultsTest(unittest.TestCase):
    VERSION = {"tactex": "0.1.0", "results_format": 1}

    def episode(self, index, strategy, success, actions):
        trial = {"id": f"can/{strategy}/{index}", "index": index, "object": "can",
                 "strategy": strategy, "depth": None, "uncertainty": "high",
                 "target_success": 0.9}
        return {"suite": "fig5", "version": self.VERSION, "trial": trial, "object": "can",
                "strategy": strategy, "steps": [],
                "outcome": {"in_goal": success, "lifted": success, "success": success,
                            "actions": actions}}

    def test_reads_and_groups_a_results_folder(self):
        with tempfile.TemporaryDirectory() as folder:
            lines = [self.episode(i, "rrg-goal", i < 3, 2 + i % 2) for i in range(4)]
            lines += [self.episode(10 + i, "open-loop", i < 1, 1) for i in range(4)]
            with open(os.path.join(folder, "results.jsonl"), "w") as out:
                out.write("".join(json.dumps(line) + "\n" for line in lines))
            results = tactex.read_results([folder])
            self.assertEqual(len(results), 8)
            self.assertEqual(results.records[0].suite, "fig5")
            groups = tactex.summarize_episodes(results, suite="fig5")
            self.assertEqual([g.strategy for g in groups], ["open-loop", "rrg-goal"])
            rrg = groups[1]
            self.assertEqual((rrg.success.successes, rrg.success.trials), (3, 4))
            self.assertAlmostEqual(rrg.actions.mean, 2.5)
            self.assertLess(rrg.success.lower, 0.75)

    def test_a_bad_line_raises_naming_the_file_and_line(self):
        with tempfile.TemporaryDirectory() as folder:
            with open(os.path.join(folder, "results.jsonl"), "w") as out:
                out.write(json.dumps(self.episode(0, "rrg-goal", True, 2)) + "\n{\"suite\": 5}\n")
            with self.assertRaisesRegex(tactex.Error, r"results\.jsonl:2"):
                tactex.read_results([folder])


if __name__ == "__main__":
    unittest.main()
