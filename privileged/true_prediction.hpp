#pragma once
// The DER-n ablation `der.prediction = simulator`: the *true* next observation in place of the
// paper's image-based prediction. It pushes the hidden scene in the simulator and renders it,
// so it separates prediction error from the entropy objective. Privileged (it reads hidden
// state): the bench's ablation only, never a policy's default.
#include <unordered_map>

#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/policies/lookahead.hpp"

namespace laxray {

class SimulatorPrediction : public NextObservationModel {
 public:
  explicit SimulatorPrediction(const SceneModel& model);
  // the true state behind the real observation the next decision starts from (the rollout
  // calls it before each decision)
  void set_root(const SceneState& state, const Observation& obs);
  // the observation after simulating `push` from the state that produced `obs` (the root or
  // an observation this model returned); laxray::Error for any other observation
  Observation next(const Observation& obs, const PushAction& push, PixelRect& changed) override;

 private:
  struct KeyHash {
    size_t operator()(const ObservationKey& k) const { return static_cast<size_t>(k.a ^ k.b); }
  };
  const SceneModel& model_;
  Renderer renderer_;
  Frame frame_;
  std::unordered_map<ObservationKey, SceneState, KeyHash> states_;
};

}  // namespace laxray
