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
  // m; > 0: no move (pick-and-place, or level-aware push) that sets an object down within this
  // of a place it left earlier in the search (PickPlaceMemory::revisits); 0: off. Ours (on by
  // default: results/stacked_ablations.md)
  double revisit_radius = 0.03;
};

// its keys (each stacked policy's section includes them)
const OptionTable<PickPlaceOptions>& pick_place_option_table();

// The stacked policies' pushes (stacked_pushes.hpp): DAR's candidate pushes read the object
// estimates as if everything stood on the floor; these read the estimated bodies' levels.
struct StackedPushOptions {
  // (both on by default: results/stacked_ablations.md)
  // false: DAR's candidate pushes (candidates.hpp). true: level by level on the estimated bodies:
  // the pushed object moves with every body seen resting on it (its group); only bodies whose
  // height range overlaps a group member's (or the seen target) limit its run and its blade's
  // slot; a pushed upper object stops at its support's estimated edge; the blade pushes at
  // blade_height above the object's base
  bool levels = true;
  // also push each object on past the first body it meets, carrying the seen bodies in its way,
  // until the row packs against the wall (or a body it cannot carry: one it would take off its
  // support); the run is the wall's room less the met bodies' widths
  bool chain = true;
};

// its keys (each stacked policy's section includes them)
const OptionTable<StackedPushOptions>& stacked_push_option_table();

// the actions a stacked policy chooses among: pushes and pick-and-places, or pushes only (the
// ablation of the pick-and-places)
enum class StackedActions { kAll, kPushes };

}  // namespace laxray
