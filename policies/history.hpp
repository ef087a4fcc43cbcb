#pragma once
// The history's options (search_memory.hpp's record_history keeps P'_t).
#include "laxray/base/options.hpp"

namespace laxray {

// How P'_t = min(P_t, P'_{t-1}) is kept (paper §IV-B: "a normalized sum" per observation, then
// the minimum): as the minimum itself (our default: it sums to at most 1 and shrinks as
// evidence accumulates), or renormalised to sum 1 after each minimum (`renormalise`).
//
// `values` is what the minimum is taken over (a reading of §IV-B's normalisation): the normalised
// P_t (the default), or pose counts, P_t times the number of consistent target poses: the
// minimum is kept as counts (so a column does not rise when other poses are ruled out) and
// handed to the policy on the present observation's scale, P'_t = min_t' (P_t' n_t') / n_t.
// Pose counts need a perception with poses (the exact oracle); Gupta-2013's P(x), from seen
// occluder pixels, has none and keeps the distribution minimum under either value.
struct HistoryOptions {
  enum class Values { kDistribution, kPoseCounts };
  bool renormalise = false;
  Values values = Values::kDistribution;
};
// its keys (a scenario's "history" object; every policy that keeps P'; docs/options.md)
const OptionTable<HistoryOptions>& history_option_table();

}  // namespace laxray
