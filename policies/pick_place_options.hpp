#pragma once
// The options of the stacked policies' candidate pick-and-places (pick_place_candidates.hpp)
// and the actions they choose among, apart so that PolicyOptions (policy.hpp) needs no more.
#include "laxray/base/options.hpp"

namespace laxray {

struct PickPlaceOptions {
  int floor_x = 3;       // floor spots across the shelf's width
  int floor_z = 2;       // floor spots along its depth
  bool restack = true;   // also the tops of other seen objects
  double margin = 0.01;  // m, kept inside a support's estimated top face and between objects
  double rest_tolerance = 0.01;  // m, how far below another's top a base may be seen and rest on it
};

// its keys (each stacked policy's section includes them)
const OptionTable<PickPlaceOptions>& pick_place_option_table();

// the actions a stacked policy chooses among: pushes and pick-and-places, or pushes only (the
// ablation of the pick-and-places)
enum class StackedActions { kAll, kPushes };

}  // namespace laxray
