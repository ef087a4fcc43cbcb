#pragma once
// 1D occupancy distributions over image columns (paper §IV-B): the collapse P(x), the history
// encoding P'_t = min(P_t, P'_{t-1}) and the entropy c_t.
#include <vector>

namespace laxray {

// P(x) = sum over rows of a (height x width) map
std::vector<double> collapse_columns(const std::vector<double>& p2d, int width, int height);

// P'_t = min(P_t, P'_{t-1}) elementwise, kept unnormalised so that mass never increases at a
// column (its total is at most 1). First step (empty previous): P'_t = P_t. If the minimum has
// no mass left (history and present disagree everywhere: possible only with perception
// errors) the history restarts from P_t.
std::vector<double> history_update(const std::vector<double>& previous,
                                   const std::vector<double>& current);

// c = -sum q log q over q = P / sum(P) (0 log 0 = 0), 0 for an all-zero P. Normalising makes
// c measure the spread of the remaining hypotheses, not the mass the min-encoding lost (with
// the paper's unnormalised form, a push that merely spreads P_t over more columns would lower
// c through the min); an all-zero prediction (DER-n: the target would have been seen) has
// c = 0, the best outcome.
double entropy(const std::vector<double>& p);

}  // namespace laxray
