// What the flat optimum (optimal.cpp) and the stacked one (optimal_stacked.cpp) share: the checks
// of a request and the layer-by-layer search with its beam fallback, over either search's states.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/privileged/optimal.hpp"

namespace laxray {

// the arguments both optima take the same way
inline void check_optimal_request(int max_actions, double reveal) {
  if (max_actions < 0) throw Error("optimal: max_actions must be >= 0");
  if (!(reveal > 0 && reveal <= 1)) throw Error("optimal: reveal must be in (0, 1]");
}

// What a search does with a child it has just kept as state `id` (`kept` states in all): a child
// that shows `reveal` of the target ends the layer with it (its visibility into result); else it
// joins `next`, and at `cap` kept states the layer ends without one (`limit`). Returns whether the
// layer ends, with expand's answer in `answer`.
inline bool child_ends_layer(uint32_t id, double visible, double reveal, size_t kept, long cap,
                             std::vector<uint32_t>& next, bool& limit, OptimalResult& result,
                             int32_t& answer) {
  if (visible >= reveal) {
    result.final_visible_fraction = visible;
    answer = static_cast<int32_t>(id);
    return true;
  }
  next.push_back(id);
  if (static_cast<long>(kept) >= cap) {
    limit = true;
    answer = -1;
    return true;
  }
  return false;
}

// any order finds a shortest plan; the most visible first tends to find it early in the layer
// that holds it
template <class Visible>
void most_visible_first(std::vector<uint32_t>& states, const Visible& visible_of) {
  std::stable_sort(states.begin(), states.end(),
                   [&](uint32_t a, uint32_t b) { return visible_of[a] > visible_of[b]; });
}

// Breadth first from the root (state 0): every state of depth d before any of depth d + 1, until
// one shows `reveal` of the target, none is left or `max_states` are kept. At that limit a beam
// over the deeper levels from the states kept so far (the most visible `beam_width` of each
// level) may still find a plan, not proven shortest. Sets result's status, depth and plan.
// Search: expand(layer, depth, cap, next, limit) -> the solving state or -1, visible_of[state],
// plan_to(state).
template <class Search>
void search_in_layers(Search& search, int max_actions, double reveal, long max_states,
                      int beam_width, OptimalResult& result) {
  int32_t solved = result.initial_visible_fraction >= reveal ? 0 : -1;
  std::vector<uint32_t> layer{0}, next;
  bool limit = false;
  int depth = 1;
  for (; depth <= max_actions && solved < 0 && !limit && !layer.empty(); ++depth) {
    solved = search.expand(layer, depth, max_states, next, limit);
    if (solved < 0 && !limit) result.depth = depth;
    layer.swap(next);
  }
  if (solved >= 0) {
    result.status = OptimalStatus::kSolved;
  } else if (!limit) {
    result.status = OptimalStatus::kUnsolvable;
  } else {
    result.status = OptimalStatus::kLimit;
    std::vector<uint32_t> beam = layer;  // the partial level the limit interrupted, sorted
    most_visible_first(beam, search.visible_of);
    for (int d = depth; d <= max_actions && solved < 0 && beam_width > 0; ++d) {
      if (beam.size() > static_cast<size_t>(beam_width))
        beam.resize(static_cast<size_t>(beam_width));
      if (beam.empty()) break;
      bool ignored = false;
      solved = search.expand(beam, d, std::numeric_limits<long>::max(), next, ignored);
      beam.swap(next);
    }
    if (solved >= 0) result.status = OptimalStatus::kBound;
  }
  if (solved >= 0) result.plan = search.plan_to(solved);
  if (result.status == OptimalStatus::kSolved) result.depth = static_cast<int>(result.plan.size());
}

}  // namespace laxray
