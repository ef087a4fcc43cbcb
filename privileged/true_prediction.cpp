#include "laxray/privileged/true_prediction.hpp"

#include "laxray/base/error.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/push.hpp"

namespace laxray {

SimulatorPrediction::SimulatorPrediction(const SceneModel& model)
    : model_(model), renderer_(model) {}

void SimulatorPrediction::set_root(const SceneState& state, const Observation& obs) {
  // states of an earlier decision's lookahead are not reached again
  states_.clear();
  states_[observation_key(obs)] = state;
}

Observation SimulatorPrediction::next(const Observation& obs, const PushAction& push,
                                      PixelRect& changed) {
  auto it = states_.find(observation_key(obs));
  if (it == states_.end())
    throw Error("simulator prediction: an observation this model did not produce");
  SceneState state = it->second;
  // the push as the rollout would execute it
  const int object = object_of_label(push.label);
  if (object >= 0) push_lateral(model_, state, object, push.distance);
  renderer_.set_state(state);
  renderer_.render(frame_);
  Observation next = make_observation(model_, frame_);
  states_.emplace(observation_key(next), state);
  changed = {0, 0, next.width(), next.height()};  // hidden objects may have moved anywhere
  return next;
}

}  // namespace laxray
