#include "laxray/privileged/true_belief.hpp"

#include "laxray/engine/renderer.hpp"

namespace laxray {

std::vector<BeliefSample> TrueBelief::samples(const Observation& obs) {
  // the labels the observation shows (a push may name only those)
  std::vector<uint8_t> shown(256, 0);
  for (uint8_t l : obs.labels) shown[l] = 1;
  BeliefSample s;
  for (size_t i = 0; i < model_.object_count(); ++i) {
    const std::vector<Vec2> w = world_footprint(model_, state_, i);
    s.offset.push_back(static_cast<uint32_t>(s.world.size()));
    s.count.push_back(static_cast<uint32_t>(w.size()));
    s.world.insert(s.world.end(), w.begin(), w.end());
    s.height.push_back(model_.height[i]);
    // the labels a push names: the simulator's, for the objects the observation shows
    const uint8_t label = seg_id_of_object(static_cast<int>(i));
    s.label.push_back(static_cast<int>(i) == model_.target || !shown[label] ? kNoObject : label);
  }
  s.target = model_.target;
  return {s};
}

}  // namespace laxray
