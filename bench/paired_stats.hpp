#pragma once
// Statistics of two runs on the same scenes (laxray compare, bench/bench_compare.hpp): the paired
// difference of two success rates with its interval, Holm's step-down adjustment, the standard
// normal quantile, and the power of the exact McNemar test (the smallest drop a run could see and
// the pairs needed to see a given drop). Each is a pure function of counts.
#include <vector>

#include "laxray/bench/bench_stats.hpp"

namespace laxray {

// The Wald interval with Bonett and Price's adjustment (Bonett & Price 2012) of p2 - p1 for paired
// binary outcomes on n = a + b + c + d units: a = both succeeded, b = the first only, c = the
// second only, d = neither. With b~ = (b + 1) / (n + 2) and c~ = (c + 1) / (n + 2): centre c~ - b~,
// half-width z sqrt((b~ + c~ - (c~ - b~)^2) / (n + 2)), clamped to [-1, 1]. It depends on the
// discordant pairs and n only, so an identical rerun's interval narrows as n grows; Newcombe's
// hybrid interval, with no discordant pairs, is as wide as the Wilson intervals' asymmetry,
// which depends on the success rate instead ([0, 0] at 50 %). [0, 0] when n = 0.
Interval paired_difference_interval(long a, long b, long c, long d, double z = kZ95);

// the standard normal quantile Phi^-1(p) for p in (0, 1) (bisection on erfc to full precision)
double normal_quantile(double p);

// Holm's step-down adjusted p-values, in the order given: the i-th smallest p becomes
// max over j <= i of min(1, (k - j + 1) p_(j)); rejecting where it is <= alpha controls the
// family-wise error rate over the k tests at alpha
std::vector<double> holm_adjust(const std::vector<double>& p);

// Power of the exact two-sided McNemar test at level `alpha` to find a drop of `drop` (a
// fraction of the pairs: b - c = drop x pairs, b = the baseline's successes the candidate lost)
// among `pairs` pairs whose discordance (b + c) / pairs is `discordance`. A drop needs at least
// that much discordance, so max(discordance, drop) is used. The exact conditional test at the
// expected discordant count m = round(pairs x discordance): b ~ Binomial(m, (psi + drop) / 2 psi),
// rejected where p <= alpha and b > c.
double mcnemar_power(long pairs, double discordance, double drop, double alpha);

// the smallest drop on a grid of 0.001 (a tenth of a point) that the test finds with at least
// `power`; -1 when even a drop of every pair is not found (too few pairs for `alpha`)
double min_detectable_drop(long pairs, double discordance, double alpha, double power);

// the fewest pairs whose test finds `drop` with at least `power` (doubling, then bisection:
// the exact test's power is saw-toothed in the pairs, so this is the first crossing found, within
// a few pairs of the smallest); -1 above 10^7 pairs
long pairs_for_drop(double drop, double discordance, double alpha, double power);

}  // namespace laxray
