#include "tactex/estimation/filter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"

namespace tactex::estimation {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The largest residual of the kept factors at each cell.
std::vector<double> WorstResiduals(const ObservationLikelihood& likelihood,
                                   const std::vector<bool>& keep) {
  std::vector<double> worst(likelihood.num_poses, 0.0);
  for (size_t t = 0; t < likelihood.terms.size(); ++t) {
    if (!keep[t]) continue;
    const std::vector<double>& z = likelihood.terms[t].residual_sigmas;
    for (int n = 0; n < likelihood.num_poses; ++n) worst[n] = std::max(worst[n], z[n]);
  }
  return worst;
}

std::string Describe(const DroppedTerm& term, const model::HandModel& hand) {
  std::ostringstream out;
  out << MotionName(term.motion);
  switch (term.kind) {
    case TermKind::kSweptPath:
      out << " swept path";
      break;
    case TermKind::kContact:
      out << " contact " << term.contact << " (" << hand.sensors()[term.sensor].name << ")";
      break;
    case TermKind::kFelt:
      // The wrist felt the stop: a contact with no tactile sensor, so no sensor to name.
      out << " stop felt at the wrist";
      break;
  }
  out << " at " << term.min_residual_sigmas << " sigma";
  return out.str();
}

// Checked before the models are built, so that a bad field is named by its path in the
// filter's config.
FilterConfig Validated(FilterConfig config) {
  ThrowIfInvalid(config, "FilterConfig");
  return config;
}

}  // namespace

std::string_view RecoveryName(Recovery recovery) {
  switch (recovery) {
    case Recovery::kNone:
      return "none";
    case Recovery::kDroppedTerms:
      return "dropped_terms";
    case Recovery::kTempered:
      return "tempered";
  }
  return "unknown";
}

bool FilterConfig::IsValid(std::string* error) const {
  return CheckNested(observation, "observation", error) &&
         CheckNested(transition, "transition", error) &&
         CheckPositive(explain_sigmas, "explain_sigmas", error) &&
         CheckNonNegative(support_threshold, "support_threshold", error) &&
         CheckNested(adaptive_grid, "adaptive_grid", error);
}

Filter::Filter(const model::HandModel& hand, const model::ObjectModel& object,
               const geometry::SignedDistanceField& sdf, ExecutionContext& context,
               FilterConfig config)
    : config_(Validated(std::move(config))),
      observation_model_(hand, object, sdf, context, config_.observation),
      transition_model_(object, config_.transition, &hand, &sdf) {}

belief::Belief Filter::Observe(const belief::Belief& prior, const Observation& observation,
                               UpdateResult* result) const {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<int> support = prior.Support(config_.support_threshold);
  const ObservationLikelihood likelihood =
      observation_model_.Evaluate(prior.grid(), support, observation);
  result->num_cells_evaluated = static_cast<int>(support.size());
  result->num_terms = static_cast<int>(likelihood.terms.size());
  if (likelihood.terms.empty()) {
    result->observation_ms = MillisecondsSince(start);
    return prior;
  }

  const double k = config_.explain_sigmas;
  std::vector<bool> keep(likelihood.terms.size(), true);
  std::vector<double> worst = WorstResiduals(likelihood, keep);
  result->best_residual_sigmas = *std::min_element(worst.begin(), worst.end());
  result->explained = result->best_residual_sigmas <= k;
  double temper = 1.0;
  if (!result->explained) {
    // Factors that no cell explains on their own are dropped.
    for (size_t t = 0; t < likelihood.terms.size(); ++t) {
      const TermValues& term = likelihood.terms[t];
      const double best = term.min_residual_sigmas();
      if (best <= k) continue;
      keep[t] = false;
      result->dropped_terms.push_back({term.kind, term.motion, term.contact, term.sensor, best});
    }
    worst = WorstResiduals(likelihood, keep);
    const double best_after = *std::min_element(worst.begin(), worst.end());
    std::ostringstream message;
    message << "no cell explains the observation (best cell " << result->best_residual_sigmas
            << " sigma > " << k << ")";
    if (!result->dropped_terms.empty()) {
      message << "; dropped";
      for (size_t d = 0; d < result->dropped_terms.size(); ++d) {
        message << (d ? ", " : " ")
                << Describe(result->dropped_terms[d], observation_model_.hand());
      }
    }
    if (best_after <= k) {
      result->recovery = Recovery::kDroppedTerms;
    } else {
      // Each factor is explainable but no cell explains them together: temper the rest so the
      // best cell's misfit is that of one k-σ residual.
      double best_misfit = std::numeric_limits<double>::infinity();
      for (int n = 0; n < likelihood.num_poses; ++n) {
        double misfit = 0.0;
        for (size_t t = 0; t < likelihood.terms.size(); ++t) {
          if (!keep[t]) continue;
          const double z = likelihood.terms[t].residual_sigmas[n];
          misfit += 0.5 * z * z;
        }
        best_misfit = std::min(best_misfit, misfit);
      }
      temper = std::min(1.0, 0.5 * k * k / best_misfit);
      result->recovery = Recovery::kTempered;
      message << "; the rest still unexplained (" << best_after << " sigma), tempered by "
              << temper;
    }
    result->message = message.str();
  }
  result->temper = temper;

  // log b̄(s') + β log Pr(o | s'), normalized with the largest term factored out.
  const std::vector<double> log_likelihood = likelihood.Total(keep);
  std::vector<double> log_posterior(support.size());
  double max_log = -std::numeric_limits<double>::infinity();
  for (size_t n = 0; n < support.size(); ++n) {
    TACTEX_CHECK(std::isfinite(log_likelihood[n]));
    log_posterior[n] = std::log(prior.probability(support[n])) + temper * log_likelihood[n];
    max_log = std::max(max_log, log_posterior[n]);
  }
  std::vector<double> weights(prior.num_cells(), 0.0);
  double sum = 0.0;
  for (size_t n = 0; n < support.size(); ++n) {
    const double w = std::exp(log_posterior[n] - max_log);
    weights[support[n]] = w;
    sum += w;
  }
  result->log_evidence = max_log + std::log(sum);
  result->observation_ms = MillisecondsSince(start);
  return belief::Belief(prior.grid(), std::move(weights));
}

belief::Belief Filter::Grow(const belief::Belief& belief, const model::Wrt& wrt,
                            const Observation& observation, UpdateResult* result) const {
  const belief::AdaptiveGridConfig& adaptive = config_.adaptive_grid;
  if (!adaptive.enabled) return belief;
  belief::PoseBox box = belief::RegionToCover(belief, adaptive);
  transition_model_.Reach(belief, wrt, observation, &box);
  const belief::PoseGrid grid = belief::GrownGrid(belief.grid(), box, adaptive);
  if (grid == belief.grid()) return belief;
  result->grid_changed = true;
  return belief.Resample(grid);
}

UpdateResult Filter::Update(const belief::Belief& belief, const model::Wrt& wrt,
                            const geometry::TablePose& at, const Observation& observation) const {
  return UpdateLattice(belief, wrt, at, observation, /*grow=*/false);
}

belief::AdaptiveGridConfig Filter::RefitConfig() const {
  belief::AdaptiveGridConfig config = config_.adaptive_grid;
  // A symmetric object's θ says nothing the goal needs: its fine lattice keeps coarse θ cells.
  if (observation_model_.object().symmetric) config.min_cell[2] = 2.0 * geometry::kPi;
  return config;
}

belief::AdaptiveBelief Filter::Start(const belief::Belief& prior) const {
  return belief::AdaptiveBelief::Refit(prior, std::nullopt, RefitConfig());
}

AdaptiveUpdateResult Filter::Update(const belief::AdaptiveBelief& belief, const model::Wrt& wrt,
                                    const geometry::TablePose& at,
                                    const Observation& observation) const {
  UpdateResult coarse = UpdateLattice(belief.coarse(), wrt, at, observation, /*grow=*/true);
  std::optional<belief::Belief> fine;
  int fine_cells = 0;
  double fine_ms = 0.0;
  // A re-orientation turns the mass far beyond the fine lattice: it is made anew afterwards.
  if (belief.fine() && observation.feasible && wrt.kind != model::WrtKind::kReorient) {
    const auto start = std::chrono::steady_clock::now();
    try {
      UpdateResult fine_result =
          UpdateLattice(*belief.fine(), wrt, at, observation, /*grow=*/false);
      // The fine lattice is trusted only where the coarse one agrees that the observation is
      // explained: otherwise the truth may lie outside it.
      if (fine_result.explained || !coarse.explained) fine = std::move(fine_result.belief);
      fine_cells = fine_result.num_cells_evaluated;
    } catch (const Error&) {
      // Every component moved the fine mass off its lattice: the coarse one keeps it.
    }
    fine_ms = MillisecondsSince(start);
  }
  belief::AdaptiveBelief refit =
      belief::AdaptiveBelief::Refit(coarse.belief, std::move(fine), RefitConfig());
  return {.coarse = std::move(coarse),
          .belief = std::move(refit),
          .fine_cells_evaluated = fine_cells,
          .fine_ms = fine_ms};
}

UpdateResult Filter::UpdateLattice(const belief::Belief& belief, const model::Wrt& wrt,
                                   const geometry::TablePose& at, const Observation& observation,
                                   bool grow) const {
  UpdateResult result{.belief = belief};
  if (!observation.feasible) {
    result.applied = false;
    return result;
  }
  auto start = std::chrono::steady_clock::now();
  const belief::Belief adapted = grow ? Grow(belief, wrt, observation, &result) : belief;
  result.adapt_ms = MillisecondsSince(start);
  if (wrt.kind == model::WrtKind::kReorient) {
    const belief::Belief observed = Observe(adapted, observation, &result);
    start = std::chrono::steady_clock::now();
    TransitionResult transition = transition_model_.Apply(observed, wrt, at, observation);
    result.transition_ms = MillisecondsSince(start);
    result.belief = std::move(transition.belief);
    result.transition_dropped_mass = transition.dropped_mass;
    result.grid_changed = result.grid_changed || transition.grid_changed;
    return result;
  }
  start = std::chrono::steady_clock::now();
  TransitionResult transition = transition_model_.Apply(adapted, wrt, at, observation);
  result.transition_ms = MillisecondsSince(start);
  result.transition_dropped_mass = transition.dropped_mass;
  result.transition_pushed_mass = transition.pushed_mass;
  result.grid_changed = result.grid_changed || transition.grid_changed;
  result.belief = Observe(transition.belief, observation, &result);
  const TransitionModelConfig& motion = config_.transition;
  if (!result.explained && transition.moved && motion.contact_motion == ContactMotion::kPush &&
      motion.sigma_unexplained_m > 0.0) {
    // No pose explains what the hand read after it touched: the object moved otherwise than
    // predicted. Weigh the reading again on a wider prediction rather than stay confident.
    const double observed_ms = result.observation_ms;
    UpdateResult widened = result;
    widened.dropped_terms.clear();
    widened.belief =
        Observe(transition_model_.Spread(transition.belief, motion.sigma_unexplained_m),
                observation, &widened);
    widened.widened = true;
    widened.observation_ms += observed_ms;
    widened.unexplained_before_widening_sigmas = result.best_residual_sigmas;
    return widened;
  }
  return result;
}

}  // namespace tactex::estimation
