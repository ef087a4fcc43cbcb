#pragma once
// The stacked policies' pushes (docs/stacked.md, "Policies"): DAR's candidate pushes
// (candidates.hpp) read the object estimates as if everything stood on the floor, so on a
// stacked shelf every object with something on it, or on something, has an estimated box that
// overlaps another's in x and gets no room; these options read the estimated bodies' height
// ranges instead (pick_place_candidates.hpp) and can push a row of objects together.
#include <cstdint>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/pick_place_options.hpp"

namespace laxray {

class NextObservationModel;  // lookahead.hpp

// one candidate push and the labels it is predicted to move (the pushed object first)
struct StackedPush {
  PushAction action;
  std::vector<uint8_t> moved;
  std::vector<int> shifts;  // each one's predicted pixel shift (a body met later moves less)
};

// the candidate pushes: candidate_pushes(obs, est, candidates) when both options are off (each
// with its object alone in `moved`), the level-aware ones (and chains) otherwise
std::vector<StackedPush> stacked_pushes(const Observation& obs, const SceneEstimate& est,
                                        const CandidateOptions& candidates,
                                        const StackedPushOptions& options);
// the same, the actions only
std::vector<PushAction> stacked_candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                                 const CandidateOptions& candidates,
                                                 const StackedPushOptions& options);

// the observation after `push` as `model` predicts it: the pushed object moved by its shift,
// then each body it is predicted to carry (on top of it, or met by a chain) by its own, one after
// the other; `changed` receives the rectangle outside which it equals `obs`
Observation predict_stacked_push(NextObservationModel& model, const Observation& obs,
                                 const StackedPush& push, PixelRect& changed);

// DAR's area reduction of a push that moves every object of `moved` by the push's pixel shift:
// the mass under the union of their mask columns before, less after the shift (area_reduction
// for one object)
double group_area_reduction(const SceneEstimate& est, const StackedPush& push,
                            const std::vector<double>& p);

}  // namespace laxray
