#pragma once
// The history's options (search_memory.hpp's record_history keeps P'_t).
#include "laxray/base/options.hpp"

namespace laxray {

// How P'_t = min(P_t, P'_{t-1}) is kept (paper §IV-B: "a normalized sum" per observation, then
// the minimum): as the minimum itself (our default: it sums to at most 1 and shrinks as
// evidence accumulates), or renormalised to sum 1 after each minimum (`renormalise`).
struct HistoryOptions {
  bool renormalise = false;
};
// its keys (a scenario's "history" object; every policy that keeps P'; docs/options.md)
const OptionTable<HistoryOptions>& history_option_table();

}  // namespace laxray
