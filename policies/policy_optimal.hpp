#pragma once
// The optimum (privileged/optimal.hpp: a search on the true state, the bench's `optimal`
// column): its options and their table, beside the policies' so that one registry of option
// sections (option_sections.hpp) holds them all (its section: the optimum's row, registry.cpp).
#include "laxray/base/options.hpp"
#include "laxray/policies/candidates.hpp"

namespace laxray {

struct OptimalOptions {
  CandidateOptions candidates;  // the candidate pushes the policies use (the bench's)
  bool half_steps = true;       // also push half the distance to contact
  long max_states = 400000;     // distinct states to keep before giving up (status kLimit)
  // after giving up, a beam search over the deeper levels keeps this many of the most visible
  // states per level (0: none); a plan it finds is status kBound
  int beam_width = 2000;
  // Stacked scenes (a start state with an object resting on another; flat scenes never use
  // these): the search also picks and places (privileged/optimal_stacked.cpp)
  bool pick_place = true;          // plan with pick-and-places as well as pushes
  double place_grid = 0.05;        // the floor places' grid step (m), object origins
  long stacked_max_states = 3000;  // distinct states kept before giving up (then the beam)
  int stacked_beam_width = 20;     // the beam's states per level after giving up (0: none)
};

// its keys but `candidates` (the policies' own section): a scenario's "optimal" object,
// docs/options.md
const OptionTable<OptimalOptions>& optimal_option_table();

}  // namespace laxray
