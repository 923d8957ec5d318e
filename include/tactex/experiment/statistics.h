#pragma once

#include <span>

namespace tactex::experiment {

/// The confidence level of every interval in tactex's reports: the paper's Figs. 4-6 show
/// 90% confidence bounds.
inline constexpr double kReportConfidence = 0.9;

/// A success rate k/n with its exact two-sided Clopper–Pearson interval.
struct ProportionInterval {
  int successes = 0;
  int trials = 0;
  double rate = 0.0;   ///< k / n.
  double lower = 0.0;  ///< In [0, rate]; 0 exactly when k = 0.
  double upper = 1.0;  ///< In [rate, 1]; 1 exactly when k = n.
  double confidence = kReportConfidence;
};

/// The Clopper–Pearson ("exact") interval for a binomial proportion: the set of p whose
/// one-sided binomial tail at the observed k is at least (1 − confidence)/2 on each side,
/// computed as Beta quantiles with Boost.Math's `ibeta_inv`:
/// lower = B⁻¹((1−c)/2; k, n−k+1) (0 when k = 0), upper = B⁻¹((1+c)/2; k+1, n−k) (1 when k = n).
/// @throws tactex::Error unless 1 ≤ trials, 0 ≤ successes ≤ trials and 0 < confidence < 1.
ProportionInterval ClopperPearson(int successes, int trials, double confidence = kReportConfidence);

/// A sample mean with its two-sided Student-t interval, mean ± t_{(1+c)/2, n−1} · s / √n.
struct MeanInterval {
  int count = 0;
  double mean = 0.0;
  double stddev = 0.0;  ///< Sample standard deviation (n − 1 in the denominator); 0 for n = 1.
  double half_width = 0.0;  ///< NaN when count = 1: one sample gives no interval.
  double confidence = kReportConfidence;

  double lower() const { return mean - half_width; }
  double upper() const { return mean + half_width; }
  bool has_interval() const { return count >= 2; }
};

/// The mean of `values` with its Student-t interval (Boost.Math's `students_t` quantile),
/// which assumes the mean is near normal: fine for mean actions over tens of trials.
/// @throws tactex::Error when `values` is empty, holds a non-finite value, or the
/// confidence is outside (0, 1).
MeanInterval StudentTMean(std::span<const double> values, double confidence = kReportConfidence);

/// The q-quantile (0 ≤ q ≤ 1) of `values` by linear interpolation between order statistics
/// (Hyndman–Fan type 7, numpy's and R's default): q = 0.5 is the median.
/// @throws tactex::Error when `values` is empty or q is outside [0, 1].
double Quantile(std::span<const double> values, double q);

}  // namespace tactex::experiment
