#pragma once
// DER-n's model of a push (paper §IV-B): the next observation is predicted by translating the
// pushed object's pixels across the image. Pixels it uncovers are assumed to show the empty
// shelf (maximum depth) unless a partially observed object lies behind them: then that object
// is extended into them from the side it was seen on (its own depth and label).
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"

namespace laxray {

// `empty_depth` is empty_shelf_depth(obs.camera, obs.shelf), computed once per set-up. When
// `changed` is given it receives a rectangle outside which the prediction equals `obs` (empty
// when nothing changes).
Observation predict_after_push(const Observation& obs, const std::vector<float>& empty_depth,
                               const PushAction& action, PixelRect* changed = nullptr);

}  // namespace laxray
