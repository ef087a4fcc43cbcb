// The optimum's option table (policy_optimal.hpp).
#include "laxray/policies/policy_optimal.hpp"

#include <climits>

namespace laxray {

const OptionTable<OptimalOptions>& optimal_option_table() {
  using O = OptimalOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.flag("half_steps", &O::half_steps, "the search's pushes include half the way to contact")
        .integer("max_states", &O::max_states, closed(1, INT_MAX),
                 "states expanded before the search gives up (a lower bound then)")
        .integer("beam_width", &O::beam_width, closed(0, INT_MAX), "states kept per depth (0: all)")
        .flag("pick_place", &O::pick_place,
              "on a stacked scene, the search picks and places as well as pushes")
        .real("place_grid", &O::place_grid, open_closed(0.005, 1.0),
              "on a stacked scene, the grid step of the floor places (m)")
        .integer("stacked_max_states", &O::stacked_max_states, closed(1, INT_MAX),
                 "on a stacked scene, states kept before the search gives up (then the beam)")
        .integer("stacked_beam_width", &O::stacked_beam_width, closed(0, INT_MAX),
                 "on a stacked scene, states kept per depth by the beam after giving up");
    return t;
  }();
  return table;
}

}  // namespace laxray
