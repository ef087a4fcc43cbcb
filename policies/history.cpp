// The history's option table (history.hpp).
#include "laxray/policies/history.hpp"

namespace laxray {

const OptionTable<HistoryOptions>& history_option_table() {
  static const OptionTable<HistoryOptions> table = [] {
    OptionTable<HistoryOptions> t;
    t.flag("renormalise", &HistoryOptions::renormalise,
           "renormalise P'_t to sum 1 after each minimum (false: keep the minimum itself)")
        .choice("values", &HistoryOptions::values,
                {{"distribution", HistoryOptions::Values::kDistribution},
                 {"pose_counts", HistoryOptions::Values::kPoseCounts}},
                "the minimum over the normalised P_t, or over pose counts (P_t times the "
                "consistent poses; the exact oracle only; Gupta-2013 keeps its own)");
    return t;
  }();
  return table;
}

}  // namespace laxray
