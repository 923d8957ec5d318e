#include "tactex/experiment/suite.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <set>
#include <string_view>
#include <utility>

#include "tactex/common/error.h"

namespace tactex::experiment {
namespace {

constexpr std::pair<SuiteKind, std::string_view> kSuiteNames[] = {
    {SuiteKind::kFig4, "fig4"},
    {SuiteKind::kFig5, "fig5"},
    {SuiteKind::kFig6, "fig6"},
    {SuiteKind::kTiming, "timing"},
    {SuiteKind::kGoalCalibration, "goal-calibration"},
};
constexpr const char* kDrill = "power_drill";
constexpr int kFigureTrials = 100;
constexpr int kCalibrationTrials = 50;
constexpr int kTimingTrials = 5;

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// A strategy of an episode suite, as ids and --strategies name it.
struct StrategyChoice {
  planning::Strategy strategy;
  int depth;
  std::string label;
};

StrategyChoice Choice(planning::Strategy strategy, int depth = 1) {
  std::string label(planning::StrategyName(strategy));
  if (strategy == planning::Strategy::kRrgInfo) label += "-d" + std::to_string(depth);
  return {strategy, depth, label};
}

std::string TargetLabel(double target) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "t%.2f", target);
  return buffer;
}

// What one suite consists of before filtering and repetition.
struct SuiteShape {
  std::vector<std::string> objects;
  std::vector<StrategyChoice> strategies;  // Episode suites only.
  std::vector<double> targets;             // Episode suites only.
  int default_trials = kFigureTrials;
};

SuiteShape ShapeOf(const std::string& name) {
  using planning::Strategy;
  if (name == "fig4" || name == "fig5") {
    return {
        PaperObjects(),
        {Choice(Strategy::kOpenLoop), Choice(Strategy::kRrgGoal), Choice(Strategy::kRrgInfo, 2)},
        {0.9},
        kFigureTrials};
  }
  if (name == "fig6") {
    return {
        {kDrill},
        {Choice(Strategy::kRrgGoal), Choice(Strategy::kRrgInfo, 1), Choice(Strategy::kRrgInfo, 2),
         Choice(Strategy::kRrgInfo, 3), Choice(Strategy::kRrgInfoEntropy)},
        {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9},
        kFigureTrials};
  }
  if (name == "timing") return {{kDrill}, {}, {}, kTimingTrials};
  if (name == "goal-calibration") return {PaperObjects(), {}, {}, kCalibrationTrials};
  TACTEX_THROW("unknown suite '" << name
                                 << "'; valid: fig4, fig5, fig6, timing, goal-calibration, all");
}

// Whether a --strategies entry selects a label: exactly, or "rrg-info" for any depth.
bool Selects(const std::string& wanted, const std::string& label) {
  return wanted == label || (wanted == "rrg-info" && label.starts_with("rrg-info-d"));
}

bool KnownStrategyLabel(const std::string& name) {
  for (const char* label : {"open-loop", "rrg-goal", "rrg-info", "rrg-info-d1", "rrg-info-d2",
                            "rrg-info-d3", "rrg-info-entropy"}) {
    if (name == label) return true;
  }
  return false;
}

// Appends one suite's trials (not yet indexed) to `trials`.
void AddSuite(const std::string& name, const std::vector<std::string>& objects,
              const std::vector<std::string>& strategies, int repetitions, uint64_t seed,
              std::vector<Trial>* trials) {
  const SuiteShape shape = ShapeOf(name);
  const auto add = [&](Trial trial, const std::string& group, int repetition) {
    trial.suite = name;
    trial.group = group;
    trial.id = group + "/" + std::to_string(repetition);
    trial.repetition = repetition;
    trial.seed = TrialSeed(seed, trial.id);
    trials->push_back(std::move(trial));
  };
  const std::string uncertainty = name == "fig4" ? "low" : "high";
  for (int rep = 0; rep < repetitions; ++rep) {
    const size_t block_start = trials->size();
    for (const std::string& object : objects) {
      if (name == "timing") {
        for (int depth = 1; depth <= 3; ++depth) {
          Trial trial{.kind = TrialKind::kTiming,
                      .object = object,
                      .strategy = planning::Strategy::kRrgInfo,
                      .depth = depth,
                      .uncertainty = uncertainty,
                      .measure = TimingMeasure::kSelect};
          add(trial, name + "/" + object + "/select-d" + std::to_string(depth), rep);
        }
        for (TimingMeasure measure :
             {TimingMeasure::kUpdateContact, TimingMeasure::kUpdateNoContact}) {
          Trial trial{.kind = TrialKind::kTiming,
                      .object = object,
                      .uncertainty = uncertainty,
                      .measure = measure};
          add(trial, name + "/" + object + "/" + std::string(TimingMeasureName(measure)), rep);
        }
        continue;
      }
      if (name == "goal-calibration") {
        for (bool inside : {true, false}) {
          Trial trial{.kind = TrialKind::kCalibration, .object = object, .inside = inside};
          add(trial, name + "/" + object + (inside ? "/inside" : "/outside"), rep);
        }
        continue;
      }
      for (const StrategyChoice& choice : shape.strategies) {
        if (!strategies.empty() &&
            std::none_of(strategies.begin(), strategies.end(),
                         [&](const std::string& s) { return Selects(s, choice.label); })) {
          continue;
        }
        for (double target : shape.targets) {
          Trial trial{.kind = TrialKind::kEpisode,
                      .object = object,
                      .strategy = choice.strategy,
                      .depth = choice.depth,
                      .uncertainty = uncertainty,
                      .target_success = target};
          add(trial, name + "/" + object + "/" + choice.label + "/" + TargetLabel(target), rep);
        }
      }
    }
    // Each repetition's block starts one group later than the last, so that `--shard I/N`
    // (every N-th trial) deals every group to every shard even when N divides the block:
    // shards then take equally long, slow strategies and objects spread over all of them.
    const size_t block = trials->size() - block_start;
    if (block > 1) {
      std::rotate(trials->begin() + block_start, trials->begin() + block_start + rep % block,
                  trials->end());
    }
  }
}

}  // namespace

std::string_view TrialKindName(TrialKind kind) {
  switch (kind) {
    case TrialKind::kEpisode:
      return "episode";
    case TrialKind::kCalibration:
      return "calibration";
    case TrialKind::kTiming:
      return "timing";
  }
  return "?";
}

std::string_view TimingMeasureName(TimingMeasure measure) {
  switch (measure) {
    case TimingMeasure::kSelect:
      return "select";
    case TimingMeasure::kUpdateContact:
      return "update-contact";
    case TimingMeasure::kUpdateNoContact:
      return "update-no-contact";
  }
  return "?";
}

std::string Trial::strategy_label() const {
  if (!strategy) return "";
  return Choice(*strategy, depth.value_or(1)).label;
}

EpisodeConfig BaseTrialConfig() { return EpisodeConfig{}; }

EpisodeConfig Trial::EpisodeConfigFor() const {
  if (kind != TrialKind::kEpisode) {
    TACTEX_THROW("trial " << id << " is a " << TrialKindName(kind) << " trial, not an episode");
  }
  EpisodeConfig config = BaseTrialConfig();
  config.strategy = *strategy;
  config.depth = depth.value_or(1);
  config.uncertainty = Uncertainty::Parse(uncertainty.value_or("high"));
  config.target_success = target_success.value_or(0.9);
  config.seed = seed;
  return config;
}

std::string_view SuiteName(SuiteKind suite) {
  for (const auto& [value, name] : kSuiteNames) {
    if (value == suite) return name;
  }
  return "unknown";
}

SuiteKind ParseSuite(std::string_view name) {
  for (const auto& [value, known] : kSuiteNames) {
    if (known == name) return value;
  }
  TACTEX_THROW("unknown suite \"" << name << "\" (valid: " << Join(SuiteNames()) << ")");
}

bool IsEpisodeSuite(SuiteKind suite) {
  return suite == SuiteKind::kFig4 || suite == SuiteKind::kFig5 || suite == SuiteKind::kFig6;
}

std::vector<std::string> SuiteNames() {
  std::vector<std::string> names;
  for (const auto& [value, name] : kSuiteNames) names.emplace_back(name);
  return names;
}

std::vector<std::string> PaperObjects() {
  return {"bottle",       "box",     "can",         "cooler",      "cup",
          "giant_teacup", "pitcher", "power_drill", "soap_bottle", "tea_box"};
}

uint64_t TrialSeed(uint64_t suite_seed, std::string_view trial_id) {
  uint64_t hash = 0xcbf29ce484222325ull;  // FNV-1a 64.
  for (const char c : trial_id) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  return DeriveSeed(suite_seed, hash);
}

Suite MakeSuite(const SuiteOptions& options, const std::vector<std::string>& available_objects) {
  std::vector<std::string> parts;
  if (options.name == "all") {
    parts = SuiteNames();
  } else {
    ShapeOf(options.name);  // Throws for an unknown suite.
    parts = {options.name};
  }
  if (options.trials && *options.trials < 1) {
    TACTEX_THROW("--trials must be >= 1, got " << *options.trials);
  }
  for (const std::string& object : options.objects) {
    if (std::find(available_objects.begin(), available_objects.end(), object) ==
        available_objects.end()) {
      TACTEX_THROW("unknown object '" << object << "'; valid: " << Join(available_objects));
    }
  }
  for (const std::string& strategy : options.strategies) {
    if (!KnownStrategyLabel(strategy)) {
      TACTEX_THROW("unknown strategy '"
                   << strategy
                   << "'; valid: open-loop, rrg-goal, rrg-info (every depth), rrg-info-d1, "
                      "rrg-info-d2, rrg-info-d3, rrg-info-entropy");
    }
  }

  Suite suite{.name = options.name,
              .seed = options.seed,
              .trials_per_group = options.trials,
              .world = options.world,
              .adaptive_belief = options.adaptive_belief,
              .wrist_sensing = options.wrist_sensing,
              .world_options = options.world_options,
              .aim = options.aim,
              .contact_motion = options.contact_motion,
              .nominal_noise_ratio = options.nominal_noise_ratio,
              .pad_contact_on_face = options.pad_contact_on_face,
              .estimator_options = options.estimator_options,
              .planner_options = options.planner_options};
  std::set<std::string> used_objects;
  std::vector<std::string> offered_strategies;
  for (const std::string& part : parts) {
    const SuiteShape shape = ShapeOf(part);
    std::vector<std::string> objects;
    for (const std::string& object : shape.objects) {
      if (options.objects.empty() || std::find(options.objects.begin(), options.objects.end(),
                                               object) != options.objects.end()) {
        objects.push_back(object);
      }
    }
    // --objects may also name objects outside the paper's ten (a user's own, --path) for
    // the suites that run every object.
    if (shape.objects.size() > 1) {
      for (const std::string& object : options.objects) {
        if (std::find(objects.begin(), objects.end(), object) == objects.end()) {
          objects.push_back(object);
        }
      }
    }
    for (const StrategyChoice& choice : shape.strategies) {
      if (std::find(offered_strategies.begin(), offered_strategies.end(), choice.label) ==
          offered_strategies.end()) {
        offered_strategies.push_back(choice.label);
      }
    }
    const size_t before = suite.trials.size();
    AddSuite(part, objects, options.strategies, options.trials.value_or(shape.default_trials),
             options.seed, &suite.trials);
    for (size_t i = before; i < suite.trials.size(); ++i) {
      used_objects.insert(suite.trials[i].object);
      if (suite.trials[i].kind == TrialKind::kEpisode) {
        const std::string label = suite.trials[i].strategy_label();
        if (std::find(suite.strategies.begin(), suite.strategies.end(), label) ==
            suite.strategies.end()) {
          suite.strategies.push_back(label);
        }
      }
    }
  }
  for (const std::string& wanted : options.strategies) {
    if (std::none_of(offered_strategies.begin(), offered_strategies.end(),
                     [&](const std::string& label) { return Selects(wanted, label); })) {
      TACTEX_THROW("suite " << options.name << " has no strategy '" << wanted << "'; it runs "
                            << Join(offered_strategies));
    }
  }
  for (const std::string& object : options.objects) {
    if (!used_objects.contains(object)) {
      TACTEX_THROW("suite " << options.name << " does not use object '" << object
                            << "' (fig6 and timing run on power_drill only)");
    }
  }
  if (suite.trials.empty()) TACTEX_THROW("suite " << options.name << " selects no trials");
  for (size_t i = 0; i < suite.trials.size(); ++i) suite.trials[i].index = static_cast<int>(i);
  if (!options.only.empty()) {
    // Single trials keep the index they have in the whole list, and so their shard.
    std::vector<Trial> chosen;
    for (const std::string& id : options.only) {
      const auto it = std::find_if(suite.trials.begin(), suite.trials.end(),
                                   [&](const Trial& trial) { return trial.id == id; });
      if (it == suite.trials.end()) {
        TACTEX_THROW("suite " << options.name << " has no trial '" << id << "' (ids look like "
                              << suite.trials.front().id
                              << "; --objects, --strategies and --trials narrow the list)");
      }
      if (std::none_of(chosen.begin(), chosen.end(),
                       [&](const Trial& trial) { return trial.id == id; })) {
        chosen.push_back(*it);
      }
    }
    std::sort(chosen.begin(), chosen.end(),
              [](const Trial& a, const Trial& b) { return a.index < b.index; });
    suite.trials = std::move(chosen);
    used_objects.clear();
    suite.strategies.clear();
    for (const Trial& trial : suite.trials) {
      used_objects.insert(trial.object);
      const std::string label = trial.strategy_label();
      if (trial.kind == TrialKind::kEpisode &&
          std::find(suite.strategies.begin(), suite.strategies.end(), label) ==
              suite.strategies.end()) {
        suite.strategies.push_back(label);
      }
    }
    suite.only = options.only;
  }
  suite.objects.assign(used_objects.begin(), used_objects.end());
  return suite;
}

Shard Shard::Parse(std::string_view text) {
  const size_t slash = text.find('/');
  const auto parse_int = [&](std::string_view part, int* value) {
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), *value);
    return !part.empty() && error == std::errc() && end == part.data() + part.size();
  };
  Shard shard;
  if (slash == std::string_view::npos || !parse_int(text.substr(0, slash), &shard.index) ||
      !parse_int(text.substr(slash + 1), &shard.count)) {
    TACTEX_THROW("--shard: expected I/N (0 <= I < N), got '" << text << "'");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    TACTEX_THROW("--shard: need 0 <= I < N and N >= 1, got '" << text << "'");
  }
  return shard;
}

std::string Shard::ToString() const { return std::to_string(index) + "/" + std::to_string(count); }

std::vector<Trial> SelectShard(const Suite& suite, const Shard& shard) {
  std::vector<Trial> selected;
  for (const Trial& trial : suite.trials) {
    if (shard.Contains(trial)) selected.push_back(trial);
  }
  return selected;
}

}  // namespace tactex::experiment
