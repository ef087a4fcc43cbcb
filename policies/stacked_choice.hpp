#pragma once
// What DARSS and MCTSSS share of their choice (docs/stacked.md, "Policies"): their candidate
// actions of one observation, each scored by DAR's area reduction on a 1D distribution, DAR's
// cover rule applied. DARSS takes the best; MCTSSS orders a node's expansions by the scores.
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/pick_place_candidates.hpp"
#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/search_memory.hpp"
#include "laxray/policies/stacked_pushes.hpp"

namespace laxray {

struct StackedCandidate {
  ActionKind kind = ActionKind::kPush;
  StackedPush push;               // kind kPush
  PickPlaceCandidate pick_place;  // kind kPickPlace
  double score = 0;               // DAR's area reduction on the distribution
};

// the pick-and-place candidates (pick_place_candidates) that are not futile in `memory` nor
// revisits of a place (options.revisit_radius; none dropped without a memory), with none whose
// placed box shows in a column of the partly seen target (DAR's cover rule for places), scored by
// pick_place_area_reduction on p; `considered` counts the non-futile ones
std::vector<StackedCandidate> scored_pick_places(const Observation& obs, const SceneEstimate& est,
                                                 const PickPlaceOptions& options,
                                                 const PickPlaceMemory* memory,
                                                 const std::vector<double>& p,
                                                 int* considered = nullptr);

// the pushes `pushes` with none that moves a body in front of a partly seen target over more of
// its columns (DAR's cover rule, for each moved body) and, with a memory, none that sets its
// object back within options.revisit_radius of a place it left (revisits), scored by
// group_area_reduction on p
std::vector<StackedCandidate> scored_pushes(const SceneEstimate& est,
                                            const std::vector<StackedPush>& pushes,
                                            const std::vector<double>& p,
                                            const PickPlaceMemory* memory = nullptr,
                                            const PickPlaceOptions& options = {});

// the level-aware pushes of stacked_pushes less those candidates.futile_memory drops (the
// memory's futile pushes: the same object and side), as policy_candidates does for DAR's
std::vector<StackedPush> stacked_policy_pushes(const Observation& obs, const SceneEstimate& est,
                                               const SearchMemory& memory,
                                               const CandidateOptions& candidates,
                                               const StackedPushOptions& options);

// DARSS's and MCTSSS's base: the search memory plus the pick-and-places' (futile ones, the places
// left), cleared, saved and restored with it
class StackedPolicy : public MemoryPolicy {
 public:
  using MemoryPolicy::MemoryPolicy;

 protected:
  void reset_own() override { pick_memory_ = PickPlaceMemory{}; }
  std::vector<std::string> own_keys() const override { return PickPlaceMemory::keys(); }
  void save_own(PolicyState& s) const override { pick_memory_.save(s); }
  void restore_own(const PolicyState& s, const std::string& source) override {
    pick_memory_.restore(s, source);
  }
  // after the choice: a pick-and-place is no push whose futility the next decision checks (d's
  // push cleared); the pick-and-place remembered for its futility; where the moved object stood
  // remembered for the revisit rule (revisit_radius > 0)
  void finish_decision(Decision& d, const SceneEstimate& est, const PickPlaceOptions& options);

  PickPlaceMemory pick_memory_;
};

}  // namespace laxray
