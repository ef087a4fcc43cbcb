// The stacked policies' shared choice (stacked_choice.hpp).
#include "laxray/policies/stacked_choice.hpp"

namespace laxray {

namespace {

// does a placed box show in a column of the seen target?
bool covers_target(const std::vector<uint8_t>& cols, const ObjectEstimate& target) {
  for (int u = target.u_min; u <= target.u_max; ++u)
    if (target.columns[static_cast<size_t>(u)] && cols[static_cast<size_t>(u)]) return true;
  return false;
}

}  // namespace

std::vector<StackedCandidate> scored_pick_places(const Observation& obs, const SceneEstimate& est,
                                                 const PickPlaceOptions& options,
                                                 const PickPlaceMemory* memory,
                                                 const std::vector<double>& p, int* considered) {
  std::vector<StackedCandidate> out;
  int n = 0;
  for (const PickPlaceCandidate& c : pick_place_candidates(obs, est, options)) {
    if (memory &&
        (memory->is_futile(c.action, est) ||
         memory->revisits(c.action.label, c.action.dx, c.action.dz, options.revisit_radius, est)))
      continue;
    ++n;
    const std::vector<uint8_t> cols = placed_columns(obs, c);
    // DAR's cover rule for places: never onto columns of a partly seen target
    if (est.target_seen && covers_target(cols, est.target)) continue;
    StackedCandidate k;
    k.kind = ActionKind::kPickPlace;
    k.pick_place = c;
    k.score = pick_place_area_reduction(*est.find(c.action.label), cols, p);
    out.push_back(k);
  }
  if (considered) *considered = n;
  return out;
}

std::vector<StackedCandidate> scored_pushes(const SceneEstimate& est,
                                            const std::vector<StackedPush>& pushes,
                                            const std::vector<double>& p,
                                            const PickPlaceMemory* memory,
                                            const PickPlaceOptions& options) {
  std::vector<StackedCandidate> out;
  for (const StackedPush& s : pushes) {
    if (memory &&
        memory->revisits(s.action.label, s.action.distance, 0, options.revisit_radius, est))
      continue;
    bool covers = false;
    for (size_t k = 0; k < s.moved.size() && !covers; ++k) {
      const ObjectEstimate* o = est.find(s.moved[k]);
      if (!o) continue;
      PushAction a = s.action;
      a.pixel_shift = s.shifts[k];
      covers = covers_seen_target_more(est, *o, a);
    }
    if (covers) continue;
    StackedCandidate k;
    k.push = s;
    k.score = group_area_reduction(est, s, p);
    out.push_back(k);
  }
  return out;
}

std::vector<StackedPush> stacked_policy_pushes(const Observation& obs, const SceneEstimate& est,
                                               const SearchMemory& memory,
                                               const CandidateOptions& candidates,
                                               const StackedPushOptions& options) {
  std::vector<StackedPush> out;
  for (const StackedPush& s : stacked_pushes(obs, est, candidates, options)) {
    bool futile = false;
    if (candidates.futile_memory)
      for (const PushAttempt& f : memory.futile)
        futile |= f.label == s.action.label && f.side == s.action.side;
    if (!futile) out.push_back(s);
  }
  return out;
}

void StackedPolicy::finish_decision(Decision& d, const SceneEstimate& est,
                                    const PickPlaceOptions& options) {
  const bool pick = d.has_action && d.kind == ActionKind::kPickPlace;
  if (pick) {
    d.action = PushAction{};
    memory_.has_last = false;
  }
  pick_memory_.remember(pick ? &d.pick_place : nullptr, est);
  if (d.has_action && options.revisit_radius > 0)
    pick_memory_.visit(pick ? d.pick_place.label : d.action.label, est);
}

}  // namespace laxray
