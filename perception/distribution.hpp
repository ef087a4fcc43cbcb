#pragma once
// 1D occupancy distributions over image columns (paper §IV-B): the collapse P(x), the history
// encoding P'_t = min(P_t, P'_{t-1}) and the entropy c_t.
#include <cstddef>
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

// The paper's encoding on a *predicted* observation (DER-n): P' = min(P, P'_{t-1}) literally,
// with no restart. A minimum with no mass left says that the target would have been revealed
// wherever it could still be: its entropy (paper_entropy) is 0, the best outcome.
std::vector<double> history_min(const std::vector<double>& previous,
                                const std::vector<double>& current);

// The paper's entropy (§IV-B), c = -sum_x P'(x) log P'(x) on the unnormalised P' (0 log 0 = 0):
// it falls both as the hypotheses narrow and as the min-encoding removes mass, and is 0 when
// no mass is left. DER-n's objective by default.
double paper_entropy(const std::vector<double>& p);

// The normalised entropy: -sum q log q over q = P / sum(P) (0 log 0 = 0), 0 for an all-zero P.
// It measures the spread of the remaining hypotheses only, not the mass the min-encoding lost.
// Recorded as each decision's `entropy` (c_t's spread), and DER-n's objective with
// `der.entropy = normalised` (this project's earlier variant, kept for the ablation).
double entropy(const std::vector<double>& p);

// The paper's IoU (after X-RAY) of a predicted map against the ground truth, each first scaled
// so that its maximum is 1 (an all-zero map stays zero): positives are pixels above
// `threshold`; a pixel matches when it is within `tolerance` of the ground truth; matched
// positives are true positives, matched non-positives true negatives, and
// IoU = TP / (pixels - TN) (every pixel that is not a true negative counts in the union);
// 1 when every pixel is a true negative. Same definition as scripts/train_fcn.py's iou().
double occupancy_iou(const float* predicted, const float* truth, size_t pixels,
                     double threshold = 0.1, double tolerance = 0.2);
double occupancy_iou(const double* predicted, const double* truth, size_t pixels,
                     double threshold = 0.1, double tolerance = 0.2);

}  // namespace laxray
