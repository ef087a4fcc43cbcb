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

// The same prediction written into `next`, which must equal `obs` on entry (a scratch copy
// reused across the pushes from one observation: restoring `changed` from `obs` makes it equal
// `obs` again). `box`, when given, is label_box(obs, action.label) (saves a pass over the image
// when several pushes of one label are predicted).
void predict_after_push_into(const Observation& obs, const std::vector<float>& empty_depth,
                             const PushAction& action, const PixelRect* box, Observation& next,
                             PixelRect* changed = nullptr);

// the pixel rectangle of `label` in `obs` (empty when absent): the part of the image a push of
// that label starts from
PixelRect label_box(const Observation& obs, uint8_t label);

}  // namespace laxray
