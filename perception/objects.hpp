#pragma once
// What a policy can estimate about each visible object from one observation: its mask's
// columns, and a footprint box in the shelf frame from the back-projected pixels. The paper's
// assumption fills in the unseen depth: an object extends back as far as it is wide.
#include <cstdint>
#include <vector>

#include "laxray/base/observation.hpp"

namespace laxray {

struct ObjectEstimate {
  uint8_t label = kNoObject;  // kNoObject for the target's estimate
  int pixels = 0;
  int u_min = 0, u_max = -1;     // mask columns [u_min, u_max]
  std::vector<uint8_t> columns;  // (width) 1 where the mask has a pixel in that column: I_o(x)
  double x_min = 0, x_max = 0;   // shelf-frame lateral extent of the seen surface (m)
  double z_front = 0;            // nearest seen surface along z (m)
  double z_back = 0;             // estimated: z_front + (x_max - x_min), or the target's depth
  double y_max = 0;              // highest seen point (m)
  double z_front_depth = 0;      // nearest camera depth of the mask (m)
  double mid_depth() const { return 0.5 * (z_front + z_back); }
};

// one estimate per object label present (ascending label), and the target's (if seen)
struct SceneEstimate {
  std::vector<ObjectEstimate> objects;
  bool target_seen = false;
  ObjectEstimate target;
  const ObjectEstimate* find(uint8_t label) const;
};

SceneEstimate estimate_objects(const Observation& obs);

}  // namespace laxray
