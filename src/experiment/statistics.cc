#include "tactex/experiment/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "tactex/common/error.h"

namespace tactex::experiment {
namespace {

void CheckConfidence(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    TACTEX_THROW("confidence must be in (0, 1), got " << confidence);
  }
}

}  // namespace

ProportionInterval ClopperPearson(int successes, int trials, double confidence) {
  CheckConfidence(confidence);
  if (trials < 1) TACTEX_THROW("a success rate needs at least one trial, got " << trials);
  if (successes < 0 || successes > trials) {
    TACTEX_THROW("successes must be in [0, " << trials << "], got " << successes);
  }
  const double alpha = 1.0 - confidence;
  const double k = successes;
  const double n = trials;
  ProportionInterval interval;
  interval.successes = successes;
  interval.trials = trials;
  interval.rate = k / n;
  interval.confidence = confidence;
  // The Beta quantiles degenerate at the ends (a Beta(0, ·) is a point mass at 0), so the
  // bounds there are set exactly rather than asked of ibeta_inv.
  interval.lower = successes == 0 ? 0.0 : boost::math::ibeta_inv(k, n - k + 1.0, alpha / 2.0);
  interval.upper =
      successes == trials ? 1.0 : boost::math::ibeta_inv(k + 1.0, n - k, 1.0 - alpha / 2.0);
  // A NaN here means Boost.Math was miscompiled (see the root CMakeLists.txt on rounding).
  TACTEX_CHECK(std::isfinite(interval.lower) && std::isfinite(interval.upper));
  return interval;
}

MeanInterval StudentTMean(std::span<const double> values, double confidence) {
  CheckConfidence(confidence);
  if (values.empty()) TACTEX_THROW("a mean needs at least one value");
  for (double v : values) {
    if (!std::isfinite(v)) TACTEX_THROW("a mean's values must be finite, got " << v);
  }
  MeanInterval result;
  result.count = static_cast<int>(values.size());
  result.confidence = confidence;
  result.mean = std::accumulate(values.begin(), values.end(), 0.0) / result.count;
  if (result.count < 2) {
    result.half_width = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  double sum_sq = 0.0;
  for (double v : values) sum_sq += (v - result.mean) * (v - result.mean);
  result.stddev = std::sqrt(sum_sq / (result.count - 1));
  const boost::math::students_t t(result.count - 1);
  const double t_quantile = boost::math::quantile(t, 0.5 + confidence / 2.0);
  TACTEX_CHECK(std::isfinite(t_quantile));
  result.half_width = t_quantile * result.stddev / std::sqrt(static_cast<double>(result.count));
  return result;
}

double Quantile(std::span<const double> values, double q) {
  if (values.empty()) TACTEX_THROW("a quantile needs at least one value");
  if (!(q >= 0.0 && q <= 1.0)) TACTEX_THROW("a quantile must be in [0, 1], got " << q);
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const double position = q * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

}  // namespace tactex::experiment
