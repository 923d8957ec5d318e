// tactex: task-driven tactile exploration from the command line.
#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <iostream>
#include <string>
#include <system_error>

#include "commands.h"
#include "report_command.h"
#include "tactex/common/error.h"
#include "tactex/experiment/episode.h"
#include "tactex/world/simulated_world.h"
#include "view_command.h"

namespace {

// MuJoCo prints its warnings on stdout (into a `--json -` document) and appends them to
// MUJOCO_LOG.TXT in the working folder. The warnings that matter end the action with a
// world::SimulationDiverged, whose one line on stderr says what MuJoCo found; the text
// itself is dropped.
void DropMujocoWarning(const char* /*message*/) {}

// Reads the whole of `text` as a number; false for anything else (CLI11 would read "-1"
// into an unsigned seed as 2^64 - 1, and 1e23 as 2^64 - 1 too).
template <typename Number>
bool ReadNumber(const std::string& text, Number* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return !text.empty() && error == std::errc() && end == text.data() + text.size();
}

// Number options are checked as text while parsing, so that a bad value is rejected before
// any work starts (an rrg-info episode compiles its planner tables first, for a minute).
const CLI::Validator kSeed(
    [](std::string& text) -> std::string {
      uint64_t value = 0;
      if (ReadNumber(text, &value)) return "";
      return "a seed must be a whole number from 0 to 18446744073709551615, got '" + text + "'";
    },
    "N", "seed");

const CLI::Validator kDepth(
    [](std::string& text) -> std::string {
      int value = 0;
      if (ReadNumber(text, &value) && value >= 1 && value <= tactex::experiment::kMaxEpisodeDepth) {
        return "";
      }
      return "depth must be 1 to " + std::to_string(tactex::experiment::kMaxEpisodeDepth) +
             ", got '" + text + "'";
    },
    "D", "depth");

const CLI::Validator kTargetSuccess(
    [](std::string& text) -> std::string {
      double value = 0.0;
      if (ReadNumber(text, &value) && value > 0.0 && value < 1.0) return "";
      return "target success must be in (0, 1), got '" + text + "'";
    },
    "P", "target success");

// An option whose text `parse` reads: accepted when it returns, refused with what it throws.
template <typename Parse>
CLI::Validator ParsedBy(Parse parse, const char* names, const char* label) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return "";
        } catch (const tactex::Error& e) {
          return e.what();
        }
      },
      names, label);
}

const CLI::Validator kWorld =
    ParsedBy([](const std::string& text) { tactex::world::ParseWorldKind(text); },
             "mujoco|geometric", "world");
const CLI::Validator kBelief =
    ParsedBy([](const std::string& text) { tactex::cli::ParseBeliefKind(text); }, "fixed|adaptive",
             "belief");
const CLI::Validator kWrist = ParsedBy(
    [](const std::string& text) { tactex::cli::ParseWristSensing(text); }, "on|off", "wrist");
const CLI::Validator kAim =
    ParsedBy([](const std::string& text) { tactex::cli::ParseAimRule(text); },
             "map|goal-mass|local-mean", "aim");

const CLI::Validator kContactMotion =
    ParsedBy([](const std::string& text) { tactex::cli::ParseContactMotion(text); }, "bump|push",
             "contact motion");

const CLI::Validator kNominalNoise(
    [](std::string& text) -> std::string {
      double value = 0.0;
      if (ReadNumber(text, &value) && value >= 0.0 && std::isfinite(value)) return "";
      return "nominal noise must be finite and >= 0, got '" + text + "'";
    },
    "RATIO", "nominal noise");

constexpr const char* kNominalNoiseHelp =
    "The noise the search expects of an action's readings, as a ratio of its likelihood's own "
    "variance: the predicted likelihood is tempered by 1 / (1 + RATIO). 0, the default, is the "
    "paper's noise-free nominal observations (docs/planning.md, \"Calibration\")";

const CLI::Validator kPadContact =
    ParsedBy([](const std::string& text) { tactex::cli::ParsePadContact(text); }, "face|centre",
             "pad contact");

constexpr const char* kPadContactHelp =
    "Where the estimator puts a pad's touch: face (the default: anywhere on the pad's face, so a "
    "reading's distance is the surface's from the pad) or centre (the paper's: at the pad's "
    "centre; docs/estimation.md)";

constexpr const char* kContactMotionHelp =
    "What the estimator predicts of a contact: bump (the default: the fitted stay/bump "
    "mixture) or push (quasi-static pushing along the hand's recorded path after first contact "
    "at each pose, the mixture where it does not push; docs/estimation.md)";

constexpr const char* kAimHelp =
    "Where the final grasp is aimed: map (the default, the paper's), goal-mass (the pose "
    "that puts the most belief mass in the goal region) or local-mean (the belief's mean over "
    "the MAP cell and its neighbours, finer than a cell)";

constexpr const char* kBeliefHelp =
    "The estimator's belief: fixed (the default: the paper's 31 x 31 x 25 grid over the prior's "
    "3 sigma) or adaptive (a coarse lattice that follows the mass and a fine one, down to 1 mm "
    "and 0.25 deg, where the mass is concentrated; docs/estimation.md)";

constexpr const char* kWristHelp =
    "The hand's wrist force/torque sensor: on (the default: a contact on any surface of the "
    "hand stops the arm's guarded move, and is felt but not located) or off (the paper's "
    "hand: only its tactile sensors stop the arm; docs/estimation.md)";

constexpr const char* kWorldOptionHelp =
    "Set one field of the world's options, KEY by its dotted path, VALUE as JSON "
    "(wrist.force_threshold_n=5, fingertip_location_noise_m=0.004); repeatable. The world's "
    "physics and sensors change, the estimator's models do not (docs/experiments.md)";

constexpr const char* kEstimatorOptionHelp =
    "Set one field of the estimator's configuration (FilterConfig), KEY by its dotted path, "
    "VALUE as JSON (observation.sigma_pad_location_m=0.003, transition.p_bump=0.2); "
    "repeatable. The estimator's models, and the planner's tables compiled from them, change; "
    "the world does not (docs/experiments.md)";

constexpr const char* kPlannerOptionHelp =
    "Set one field of the lookahead search's configuration (LookaheadConfig), KEY by its "
    "dotted path, VALUE as JSON (reduction.max_branches=8, root_branch_mass=0.95); "
    "repeatable (docs/experiments.md)";

constexpr const char* kWorldHelp =
    "Where the robot acts: mujoco (physics, the default) or geometric (the estimator's own "
    "geometry; the object never moves when touched: fast, for tests and questions that are "
    "not about physics)";

// The verbs, each with its options. Each Add*Verb registers one verb on `app`; its options
// are written into `options` while parsing.

CLI::App* AddObjectsVerb(CLI::App& app, tactex::cli::ObjectsOptions& objects) {
  CLI::App* objects_cmd =
      app.add_subcommand("objects", "List the objects, their WRTs and goal tolerances");
  objects_cmd->add_option("--path", objects.extra_roots,
                          "Also load objects from this folder (one subfolder per object)");
  objects_cmd->add_option("--json", objects.json_path,
                          "Write the list as JSON to FILE, or - for stdout");
  objects_cmd->add_option("--object", objects.object, "Only this object");
  objects_cmd->add_flag("--check", objects.check,
                        "Warn of what loads without a word but fails in episodes: a first "
                        "waypoint too close, waypoints in the table, a WRT out of reach, goal "
                        "tolerances below a belief cell, and (with --pushes) WRTs that push");
  objects_cmd->add_option("--pushes", objects.pushes,
                          "With --check: aims per WRT of a push survey in MuJoCo at errors drawn "
                          "from the high prior (default 0: no survey)");
  return objects_cmd;
}

// Poses are read after parsing (ParseTablePose), from `true_pose_text` and `at_text`.
CLI::App* AddSimulateVerb(CLI::App& app, tactex::cli::SimulateOptions& simulate,
                          std::string& true_pose_text, std::string& at_text) {
  CLI::App* simulate_cmd = app.add_subcommand(
      "simulate", "Execute one WRT in the simulator and report what the sensors felt");
  simulate_cmd->add_option("--object", simulate.object, "Object name (see `tactex objects`)")
      ->required();
  simulate_cmd->add_option("--wrt", simulate.wrt, "WRT name (see `tactex objects`)")->required();
  simulate_cmd
      ->add_option("--true-pose", true_pose_text, "Where the object really is: X,Y,THETA_DEG")
      ->required();
  simulate_cmd->add_option(
      "--at", at_text,
      "Where the WRT is aimed (the estimate ŵ): X,Y,THETA_DEG; default the true pose");
  simulate_cmd->add_flag("--lift", simulate.lift,
                         "Grasp firmly and lift 10 cm; report in-goal and lifted");
  simulate_cmd->add_option("--seed", simulate.seed, "Seed of the sensor noise (default 1)")
      ->check(kSeed);
  simulate_cmd->add_option("--world", simulate.world, kWorldHelp)->check(kWorld);
  simulate_cmd->add_option("--wrist", simulate.wrist, kWristHelp)->check(kWrist);
  simulate_cmd->add_option("--world-option", simulate.world_options, kWorldOptionHelp);
  simulate_cmd->add_option("--json", simulate.json_path,
                           "Write the result as JSON to FILE, or - for stdout");
  simulate_cmd->add_option("--path", simulate.extra_roots, "Also load objects from this folder");
  return simulate_cmd;
}

CLI::App* AddEpisodeVerb(CLI::App& app, tactex::cli::EpisodeOptions& episode) {
  CLI::App* episode_cmd = app.add_subcommand(
      "episode",
      "Localize an object by touch and grasp it: a true pose is drawn from the prior, the\n"
      "policy acts in MuJoCo (or the geometric world), and each step shows the belief's MAP,\n"
      "risk and entropy");
  episode_cmd->add_option("--object", episode.object, "Object name (see `tactex objects`)")
      ->required();
  episode_cmd->add_option("--strategy", episode.strategy,
                          "open-loop, rrg-goal, rrg-info or rrg-info-entropy (default rrg-goal)");
  episode_cmd
      ->add_option("--depth", episode.depth,
                   "Lookahead depth for rrg-info, 1 to 3 (default 1); the first rrg-info "
                   "episode of an object compiles its planner tables (about a minute, "
                   "cached)")
      ->check(kDepth);
  episode_cmd->add_option("--uncertainty", episode.uncertainty,
                          "Prior: low (1 cm, 1 cm, 3 deg), high (5 cm, 5 cm, 30 deg), or "
                          "SX_CM,SY_CM,STHETA_DEG (default high)");
  episode_cmd
      ->add_option("--target-success", episode.target_success,
                   "Stop touching once the estimated success exceeds P (default 0.9)")
      ->check(kTargetSuccess);
  episode_cmd->add_option("--seed", episode.seed, "Seed of the true pose and the sensor noise")
      ->check(kSeed);
  episode_cmd->add_option("--world", episode.world, kWorldHelp)->check(kWorld);
  episode_cmd->add_option("--wrist", episode.wrist, kWristHelp)->check(kWrist);
  episode_cmd->add_option("--world-option", episode.world_options, kWorldOptionHelp);
  episode_cmd->add_option("--belief", episode.belief, kBeliefHelp)->check(kBelief);
  episode_cmd->add_option("--aim", episode.aim, kAimHelp)->check(kAim);
  episode_cmd->add_option("--contact-motion", episode.contact_motion, kContactMotionHelp)
      ->check(kContactMotion);
  episode_cmd->add_option("--nominal-noise", episode.nominal_noise, kNominalNoiseHelp)
      ->check(kNominalNoise);
  episode_cmd->add_option("--pad-contact", episode.pad_contact, kPadContactHelp)
      ->check(kPadContact);
  episode_cmd->add_option("--estimator-option", episode.estimator_options, kEstimatorOptionHelp);
  episode_cmd->add_option("--planner-option", episode.planner_options, kPlannerOptionHelp);
  CLI::Option* json_option = episode_cmd->add_option("--json", episode.json_path,
                                                     "Write the episode as JSON to FILE, or -");
  episode_cmd
      ->add_flag("--record-view", episode.record_view,
                 "With --json: also record what `tactex view` draws (the object's mesh, the "
                 "hand at each stop, the swept paths, contacts, belief marginals per step)")
      ->needs(json_option);
  episode_cmd->add_option("--path", episode.extra_roots, "Also load objects from this folder");
  return episode_cmd;
}

CLI::App* AddPushesVerb(CLI::App& app, tactex::cli::PushesOptions& pushes) {
  CLI::App* pushes_cmd = app.add_subcommand(
      "pushes",
      "Count how often each WRT pushes the object (more than 5 mm or 3 deg): each is aimed at\n"
      "the prior's mean while the object lies at poses drawn from the prior, as at an\n"
      "episode's first action");
  pushes_cmd->add_option("--object", pushes.object, "Object name (see `tactex objects`)")
      ->required();
  pushes_cmd->add_option("--wrt", pushes.wrts, "WRT name, repeatable (default: every WRT)");
  pushes_cmd->add_option("--aims", pushes.aims, "Aims per WRT (default 200)")
      ->check(CLI::Range(1, 100000));
  pushes_cmd->add_option("--uncertainty", pushes.uncertainty,
                         "Prior: low, high, or SX_CM,SY_CM,STHETA_DEG (default high)");
  pushes_cmd->add_option("--seed", pushes.seed, "Seed of the poses and the sensor noise")
      ->check(kSeed);
  pushes_cmd->add_option("--world", pushes.world, kWorldHelp)->check(kWorld);
  pushes_cmd->add_option("--wrist", pushes.wrist, kWristHelp)->check(kWrist);
  pushes_cmd->add_option("--world-option", pushes.world_options, kWorldOptionHelp);
  pushes_cmd->add_option("--json", pushes.json_path,
                         "Write every aim and the counts as JSON to FILE, or - for stdout");
  pushes_cmd->add_option("--path", pushes.extra_roots, "Also load objects from this folder");
  return pushes_cmd;
}

CLI::App* AddDiagnoseVerb(CLI::App& app, tactex::cli::DiagnoseOptions& diagnose) {
  CLI::App* diagnose_cmd = app.add_subcommand(
      "diagnose",
      "Report whether the goal WRT alone tells every pose outside the goal set from the true\n"
      "one (the paper's condition (1)), along which axes it fails, and which WRTs repair it");
  diagnose_cmd->add_option("--object", diagnose.object, "Object name (see `tactex objects`)")
      ->required();
  diagnose_cmd->add_option("--json", diagnose.json_path, "Write the report as JSON to FILE, or -");
  diagnose_cmd->add_option("--path", diagnose.extra_roots, "Also load objects from this folder");
  return diagnose_cmd;
}

CLI::App* AddExperimentVerb(CLI::App& app, tactex::cli::ExperimentOptions& experiment) {
  CLI::App* experiment_cmd = app.add_subcommand(
      "experiment",
      "Run a suite of trials (the paper's figures, timing, goal calibration) on J workers,\n"
      "appending one JSON line per finished trial to DIR/results.jsonl; a killed run loses no\n"
      "finished trial and --resume continues it (docs/experiments.md)");
  experiment_cmd
      ->add_option("--suite", experiment.suite, "fig4, fig5, fig6, timing, goal-calibration or all")
      ->required();
  experiment_cmd
      ->add_option("--objects", experiment.objects,
                   "Only these objects, comma-separated (default: the suite's)")
      ->delimiter(',');
  experiment_cmd
      ->add_option("--strategies", experiment.strategies,
                   "Only these strategies, comma-separated: open-loop, rrg-goal, rrg-info (every "
                   "depth), rrg-info-d1..d3, rrg-info-entropy (default: the suite's)")
      ->delimiter(',');
  experiment_cmd->add_option(
      "--trials", experiment.trials,
      "Trials per group: per bar of a figure, per side of the calibration, per timing measure "
      "(default 100, 50, 5)");
  experiment_cmd->add_option("--jobs", experiment.jobs,
                             "Worker threads; each uses one core (default 1)");
  experiment_cmd->add_option("--out", experiment.out,
                             "Results folder (default results/SUITE); must be new or empty "
                             "unless --resume");
  experiment_cmd->add_option("--seed", experiment.seed,
                             "Suite seed; each trial's seed derives from it and the trial's id "
                             "(default 1)");
  experiment_cmd->add_flag("--resume", experiment.resume,
                           "Continue the run in --out, skipping the trials already there");
  experiment_cmd->add_option("--shard", experiment.shard,
                             "Run every N-th trial from the I-th, 0 <= I < N (a cluster job "
                             "array: --shard $SLURM_ARRAY_TASK_ID/N)");
  experiment_cmd
      ->add_option("--trial", experiment.only,
                   "Only these trials, by id (comma-separated), e.g. to rerun one alone: "
                   "--trial goal-calibration/box/outside/3 (same seed, same result)")
      ->delimiter(',');
  experiment_cmd->add_option("--world", experiment.world, kWorldHelp)->check(kWorld);
  experiment_cmd->add_option("--wrist", experiment.wrist, kWristHelp)->check(kWrist);
  experiment_cmd->add_option("--world-option", experiment.world_options, kWorldOptionHelp);
  experiment_cmd->add_option("--belief", experiment.belief, kBeliefHelp)->check(kBelief);
  experiment_cmd->add_option("--aim", experiment.aim, kAimHelp)->check(kAim);
  experiment_cmd->add_option("--contact-motion", experiment.contact_motion, kContactMotionHelp)
      ->check(kContactMotion);
  experiment_cmd->add_option("--nominal-noise", experiment.nominal_noise, kNominalNoiseHelp)
      ->check(kNominalNoise);
  experiment_cmd->add_option("--pad-contact", experiment.pad_contact, kPadContactHelp)
      ->check(kPadContact);
  experiment_cmd->add_option("--estimator-option", experiment.estimator_options,
                             kEstimatorOptionHelp);
  experiment_cmd->add_option("--planner-option", experiment.planner_options, kPlannerOptionHelp);
  experiment_cmd->add_option("--path", experiment.extra_roots,
                             "Also load objects from this folder");
  return experiment_cmd;
}

CLI::App* AddCalibrateVerb(CLI::App& app, tactex::cli::CalibrateOptions& calibrate) {
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate",
      "Measure an object's goal region in MuJoCo: grasps aimed off along each axis alone at\n"
      "growing errors until lifting drops, then the box of those limits checked whole and\n"
      "shrunk until at least 95% of its grasps lift at 90% confidence; prints the tolerance\n"
      "(--write puts it into object.yaml). Results go to DIR/results.jsonl (docs/objects.md)");
  calibrate_cmd->add_option("--object", calibrate.object, "Object name")->required();
  calibrate_cmd->add_option("--trials", calibrate.trials,
                            "Grasps per level of an axis, half of each sign (default 20)");
  calibrate_cmd->add_option("--box-trials", calibrate.box_trials,
                            "Grasps per check of a whole box (default 200)");
  calibrate_cmd
      ->add_option("--levels-mm", calibrate.levels_mm,
                   "The x and y errors tried, increasing, comma-separated (default "
                   "1,2,3,4,5,6,8,10,12,15,20,25,30,40,50,70)")
      ->delimiter(',');
  calibrate_cmd
      ->add_option("--levels-deg", calibrate.levels_deg,
                   "The theta errors tried, increasing, comma-separated (default "
                   "1,2,3,4,6,8,10,12,15,20,25,30)")
      ->delimiter(',');
  calibrate_cmd->add_option("--jobs", calibrate.jobs,
                            "Worker threads; each uses one core (default 1)");
  calibrate_cmd->add_option("--out", calibrate.out,
                            "Results folder (default results/calibrate/OBJECT); must be new or "
                            "empty unless --resume");
  calibrate_cmd->add_option("--seed", calibrate.seed,
                            "Seed; each grasp's seed derives from it and the grasp's id "
                            "(default 1)");
  calibrate_cmd->add_flag("--resume", calibrate.resume,
                          "Continue the run in --out, skipping the grasps already there");
  calibrate_cmd->add_flag("--write", calibrate.write,
                          "Replace the tolerance line of the object's object.yaml");
  calibrate_cmd->add_option("--world-option", calibrate.world_options, kWorldOptionHelp);
  calibrate_cmd->add_option("--json", calibrate.json_path,
                            "Also write the measurement as JSON to FILE (- for stdout only)");
  calibrate_cmd->add_option("--path", calibrate.extra_roots, "Also load objects from this folder");
  return calibrate_cmd;
}

CLI::App* AddSynthesizeVerb(CLI::App& app, tactex::cli::SynthesizeOptions& synthesize) {
  CLI::App* synthesize_cmd = app.add_subcommand(
      "synthesize",
      "Write a whole object folder from a mesh: convex parts (HACD), the mesh placed on the\n"
      "table, a goal grasp chosen among top-down pinches and side grasps by its lift rate in\n"
      "MuJoCo, its goal region calibrated as `tactex calibrate` does, and information WRTs\n"
      "chosen by `tactex diagnose`'s condition (1), each pushing at most 5 mm (docs/objects.md)");
  synthesize_cmd->add_option("--mesh", synthesize.mesh, "The mesh (OBJ, STL or PLY), z up, in m")
      ->required();
  synthesize_cmd->add_option("--mass", synthesize.mass_kg, "Mass in kg")->required();
  synthesize_cmd->add_option("--friction", synthesize.friction,
                             "Sliding friction of the hand's rubber on the object (default 0.8)");
  synthesize_cmd->add_flag("--symmetric", synthesize.symmetric,
                           "A body of revolution about z (a can, a bottle): the goal ignores "
                           "theta, which no touch can tell");
  synthesize_cmd->add_option("--convex-parts", synthesize.convex_parts,
                             "The simulator's convex parts, one `o` group each (default: HACD's)");
  synthesize_cmd
      ->add_option("--out", synthesize.out,
                   "The object folder to write, new or empty; its name is the object's")
      ->required();
  synthesize_cmd->add_option("--jobs", synthesize.jobs,
                             "Worker threads; each uses one core (default 1)");
  synthesize_cmd->add_option("--seed", synthesize.seed, "Seed of every grasp (default 1)")
      ->check(kSeed);
  synthesize_cmd->add_option("--screen-trials", synthesize.screen_trials,
                             "Grasps per goal candidate (default 24)");
  synthesize_cmd->add_option("--trials", synthesize.calibration_trials,
                             "Calibration: grasps per level of an axis (default 20)");
  synthesize_cmd->add_option("--box-trials", synthesize.box_trials,
                             "Calibration: grasps per check of a whole box (default 200)");
  synthesize_cmd
      ->add_option("--levels-mm", synthesize.levels_mm,
                   "Calibration: the x and y errors tried, as tactex calibrate's")
      ->delimiter(',');
  synthesize_cmd
      ->add_option("--levels-deg", synthesize.levels_deg,
                   "Calibration: the theta errors tried, as tactex calibrate's")
      ->delimiter(',');
  synthesize_cmd->add_option("--push-aims", synthesize.push_aims,
                             "Aims of the push survey per information WRT candidate (default "
                             "20; 0 writes no information WRTs)");
  return synthesize_cmd;
}

CLI::App* AddReportVerb(CLI::App& app, tactex::cli::ReportOptions& report) {
  CLI::App* report_cmd = app.add_subcommand(
      "report",
      "Merge results folders of `tactex experiment` and write report.md and report.html\n"
      "(success rates with 90% Clopper-Pearson bounds, mean actions with 90% Student-t\n"
      "intervals, timing and goal-calibration tables), the paper-style figures\n"
      "fig4/fig5/fig6.png (gnuplot), and viewer pages of a sample of the failed episodes");
  report_cmd->add_option("DIR", report.folders, "Results folders (each holds *.jsonl files)")
      ->required();
  report_cmd->add_option("--out", report.out_dir,
                         "Where to write report.md, report.html and the figures (default: the "
                         "first DIR's report/)");
  report_cmd->add_flag("--no-figures", report.no_figures,
                       "Do not run gnuplot; write report.md and the figures' scripts and data");
  report_cmd->add_option("--views", report.views,
                         "Failed episodes per group and cause to re-run with view recording and "
                         "link from 'why episodes failed' as views/*.html; 0 for none (default " +
                             std::to_string(tactex::cli::ReportOptions::kDefaultViews) + ")");
  report_cmd->add_option("--path", report.extra_roots,
                         "Also load objects from this folder (for the re-runs of --views)");
  report_cmd->footer(
      "\nA trial read twice (a resumed run, overlapping shards) counts once. Without gnuplot\n"
      "report.md is still written, and the exit status is 2 unless --no-figures is given.\n"
      "A view re-runs its trial from the results line and the folder's manifest.json (same\n"
      "config, seed and world) and says whether it reproduced the line; an RRG-Info re-run\n"
      "needs the object's planner tables (compiled once, about a minute, then cached).\n"
      "See docs/report.md for how to read the tables and figures.\n\n"
      "Examples:\n"
      "  tactex report results/\n"
      "  tactex report results/ --views 0          # tables and figures only, no re-runs\n"
      "  tactex report shard-1/ shard-2/ shard-3/ --out report/");
  return report_cmd;
}

CLI::App* AddViewVerb(CLI::App& app, tactex::cli::ViewOptions& view) {
  CLI::App* view_cmd = app.add_subcommand(
      "view",
      "Write an episode's viewer page: one HTML file, self-contained and offline, that shows the\n"
      "episode step by step (the scene in 3D, the belief's x-y and theta marginals, risk and\n"
      "entropy); the episode comes from tactex episode --record-view --json FILE");
  view_cmd->add_option("EPISODE", view.episode, "The episode JSON (tactex episode --record-view)")
      ->required();
  view_cmd->add_option("--out", view.out,
                       "Where to write the page (default: EPISODE with the extension .html)");
  view_cmd->footer(
      "\nExample:\n"
      "  tactex episode --object power_drill --seed 2 --record-view --json drill.json\n"
      "  tactex view drill.json   # writes drill.html; see docs/viewer.md");
  return view_cmd;
}

// CLI11's parse errors as one line and exit status 2 (docs/errors.md).
int ParseErrorExit(CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  // CLI11 calls a misspelt verb "a subcommand is required": name it and the valid ones.
  if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
    std::string verbs;
    for (const CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; })) {
      verbs += (verbs.empty() ? "" : ", ") + verb->get_name();
    }
    std::cerr << "tactex: error: unknown verb '" << argv[1] << "'; valid: " << verbs
              << " (see tactex --help)\n";
    return 2;
  }
  // Bad input of any kind exits 2 (docs/errors.md), not with CLI11's own codes.
  std::cerr << "tactex: error: " << e.what() << " (see tactex --help)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tactex;
  mju_user_warning = DropMujocoWarning;
  CLI::App app{
      "tactex: a robot hand with contact sensors localizes an object on a table by touching it,\n"
      "and grasps it once the risk of a failed grasp is low enough.\n"
      "Poses are X,Y,THETA_DEG in metres and degrees, in the table's frame."};
  app.require_subcommand(1);
  app.footer(
      "\nExamples:\n"
      "  tactex objects\n"
      "  tactex objects --check --object mybox --path my_objects/ --pushes 20\n"
      "  tactex simulate --object can --wrt grasp --true-pose 0.02,0,15 --at 0,0,0 --lift\n"
      "  tactex episode --object can --strategy rrg-goal --uncertainty high --seed 1\n"
      "  tactex episode --object power_drill --strategy rrg-info --depth 2 --seed 1\n"
      "  tactex diagnose --object box\n"
      "  tactex pushes --object tea_box --wrt sweep --aims 50\n"
      "  tactex experiment --suite fig5 --jobs 2 --out results/fig5\n"
      "  tactex calibrate --object can --jobs 2\n"
      "  tactex synthesize --mesh scan.stl --mass 0.35 --out my_objects/soup --jobs 2\n"
      "  tactex episode --object cup --seed 3 --record-view --json cup.json && tactex view "
      "cup.json\n"
      "Run `tactex VERB --help` for a verb's options.");

  cli::ObjectsOptions objects;
  cli::SimulateOptions simulate;
  std::string true_pose_text, at_text;
  cli::EpisodeOptions episode;
  cli::DiagnoseOptions diagnose;
  cli::PushesOptions pushes;
  cli::ExperimentOptions experiment;
  cli::CalibrateOptions calibrate;
  cli::SynthesizeOptions synthesize;
  cli::ReportOptions report;
  cli::ViewOptions view;
  const CLI::App* objects_cmd = AddObjectsVerb(app, objects);
  const CLI::App* simulate_cmd = AddSimulateVerb(app, simulate, true_pose_text, at_text);
  const CLI::App* episode_cmd = AddEpisodeVerb(app, episode);
  const CLI::App* diagnose_cmd = AddDiagnoseVerb(app, diagnose);
  const CLI::App* pushes_cmd = AddPushesVerb(app, pushes);
  const CLI::App* experiment_cmd = AddExperimentVerb(app, experiment);
  const CLI::App* calibrate_cmd = AddCalibrateVerb(app, calibrate);
  const CLI::App* synthesize_cmd = AddSynthesizeVerb(app, synthesize);
  const CLI::App* report_cmd = AddReportVerb(app, report);
  const CLI::App* view_cmd = AddViewVerb(app, view);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return ParseErrorExit(app, e, argc, argv);
  }

  try {
    if (*objects_cmd) return cli::RunObjects(objects);
    if (*simulate_cmd) {
      simulate.true_pose = geometry::ParseTablePose(true_pose_text, "--true-pose");
      if (!at_text.empty()) simulate.at = geometry::ParseTablePose(at_text, "--at");
      return cli::RunSimulate(simulate);
    }
    if (*episode_cmd) return cli::RunEpisode(episode);
    if (*report_cmd) return cli::RunReport(report);
    if (*view_cmd) return cli::RunView(view);
    if (*diagnose_cmd) return cli::RunDiagnose(diagnose);
    if (*pushes_cmd) return cli::RunPushes(pushes);
    if (*experiment_cmd) return cli::RunExperiment(experiment);
    if (*calibrate_cmd) return cli::RunCalibrate(calibrate);
    if (*synthesize_cmd) return cli::RunSynthesize(synthesize);
  } catch (const Error& e) {
    std::cerr << "tactex: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tactex: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
