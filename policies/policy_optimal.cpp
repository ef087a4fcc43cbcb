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
        .integer("beam_width", &O::beam_width, closed(0, INT_MAX),
                 "states kept per depth (0: all)");
    return t;
  }();
  return table;
}

}  // namespace laxray
