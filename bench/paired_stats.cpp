// Statistics of two runs on the same scenes (paired_stats.hpp).
#include "laxray/bench/paired_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "laxray/base/error.hpp"

namespace laxray {

Interval paired_difference_interval(long a, long b, long c, long d, double z) {
  if (a < 0 || b < 0 || c < 0 || d < 0)
    throw Error("paired_difference_interval: counts must be >= 0");
  const long n = a + b + c + d;
  if (n == 0) return {0, 0};
  const double m = static_cast<double>(n) + 2;
  const double bt = (static_cast<double>(b) + 1) / m, ct = (static_cast<double>(c) + 1) / m;
  const double centre = ct - bt;
  const double half = z * std::sqrt((bt + ct - centre * centre) / m);
  return {std::max(-1.0, centre - half), std::min(1.0, centre + half)};
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) throw Error("normal_quantile: p must be in (0, 1)");
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 0; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  const size_t k = p.size();
  std::vector<size_t> order(k);
  std::iota(order.begin(), order.end(), 0);
  // ascending p; ties keep the given order, so the result does not depend on the sort
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return p[i] < p[j]; });
  std::vector<double> out(k);
  double running = 0;
  for (size_t r = 0; r < k; ++r) {
    const double scaled = std::min(1.0, static_cast<double>(k - r) * p[order[r]]);
    running = std::max(running, scaled);
    out[order[r]] = running;
  }
  return out;
}

namespace {

// the largest c with 2 P(X <= c) <= alpha for X ~ Binomial(m, 1/2) and c < m - c (then b = m - c
// rejects); -1 when none
long mcnemar_critical_c(long m, double alpha) {
  double log_pmf = -static_cast<double>(m) * std::log(2.0);  // P(X = 0)
  double tail = 0;
  long best = -1;
  for (long c = 0; 2 * c < m; ++c) {
    tail += std::exp(log_pmf);
    if (2 * tail > alpha) break;
    best = c;
    log_pmf += std::log(static_cast<double>(m - c)) - std::log(static_cast<double>(c + 1));
  }
  return best;
}

// P(B >= b0) for B ~ Binomial(m, q), 0 < q < 1
double binomial_upper_tail(long m, double q, long b0) {
  const double lq = std::log(q), lr = std::log1p(-q);
  double log_pmf = std::lgamma(static_cast<double>(m) + 1) -
                   std::lgamma(static_cast<double>(b0) + 1) -
                   std::lgamma(static_cast<double>(m - b0) + 1) + static_cast<double>(b0) * lq +
                   static_cast<double>(m - b0) * lr;
  double sum = 0;
  for (long b = b0; b <= m; ++b) {
    sum += std::exp(log_pmf);
    log_pmf +=
        std::log(static_cast<double>(m - b)) - std::log(static_cast<double>(b + 1)) + lq - lr;
  }
  return std::min(1.0, sum);
}

void check_power_args(double discordance, double alpha, const char* what) {
  if (!(discordance >= 0 && discordance <= 1))
    throw Error(std::string(what) + ": discordance must be in [0, 1]");
  if (!(alpha > 0 && alpha < 1)) throw Error(std::string(what) + ": alpha must be in (0, 1)");
}

}  // namespace

double mcnemar_power(long pairs, double discordance, double drop, double alpha) {
  check_power_args(discordance, alpha, "mcnemar_power");
  if (!(drop > 0 && drop <= 1)) throw Error("mcnemar_power: drop must be in (0, 1]");
  if (pairs <= 0) return 0;
  const double psi = std::max(discordance, drop);
  const long m = std::min(pairs, std::lround(static_cast<double>(pairs) * psi));
  const long c_max = mcnemar_critical_c(m, alpha);
  if (m <= 0 || c_max < 0) return 0;
  const double q = (psi + drop) / (2 * psi);  // the share of the discordant pairs that are losses
  const long b0 = m - c_max;
  if (q >= 1) return 1;
  return binomial_upper_tail(m, q, b0);
}

double min_detectable_drop(long pairs, double discordance, double alpha, double power) {
  check_power_args(discordance, alpha, "min_detectable_drop");
  auto found = [&](long milli) {
    return mcnemar_power(pairs, discordance, static_cast<double>(milli) / 1000, alpha) >= power;
  };
  if (!found(1000)) return -1;
  // bisection on the grid, then down while the drop below is still found (the first crossing)
  long lo = 0, hi = 1000;
  while (hi - lo > 1) {
    const long mid = (lo + hi) / 2;
    (found(mid) ? hi : lo) = mid;
  }
  while (hi > 1 && found(hi - 1)) --hi;
  return static_cast<double>(hi) / 1000;
}

long pairs_for_drop(double drop, double discordance, double alpha, double power) {
  check_power_args(discordance, alpha, "pairs_for_drop");
  if (!(drop > 0 && drop <= 1)) throw Error("pairs_for_drop: drop must be in (0, 1]");
  const long cap = 10000000;
  long hi = 1;
  while (mcnemar_power(hi, discordance, drop, alpha) < power) {
    if (hi >= cap) return -1;
    hi = std::min(cap, hi * 2);
  }
  long lo = hi / 2;  // not found there (or 0)
  while (hi - lo > 1) {
    const long mid = (lo + hi) / 2;
    (mcnemar_power(mid, discordance, drop, alpha) >= power ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace laxray
