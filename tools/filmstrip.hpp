#pragma once
// One filmstrip column (paper Fig. 6): the colour image with the blade and push arrow (or a
// pick-and-place: the picked top outlined, where it goes, an arrow between) over the
// depth image with P_t (yellow), P'_{t-1} (blue) and P'_t (white) along its bottom. Used by
// `laxray rollout` (filmstrip.png) and `laxray plan` (plan.png).
#include "laxray/bench/rollout.hpp"
#include "laxray/tools/plot.hpp"

namespace laxray {

Image8 filmstrip_column(const Camera& camera, const StepFrame& frame);

}  // namespace laxray
