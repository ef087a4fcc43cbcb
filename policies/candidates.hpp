#pragma once
// Candidate pushes (paper §IV-B): for each visible object up to two, one from each edge of its
// mask, where the blade fits beside the object (and on its way in from the shelf opening) and
// the object has room to move. The distance is how far the object can go before it would touch
// another observed object (or the seen target) or a wall, less one blade thickness (our choice:
// a push that closes a gap completely leaves objects no blade can reach again); pushes never run
// into known things.
#include <cstdint>
#include <vector>

#include "base/action.hpp"
#include "base/observation.hpp"
#include "policies/objects.hpp"

namespace laxray {

struct CandidateOptions {
  double blade_height = 0.02;       // m above the floor: low, so objects slide, not topple
  double min_push_distance = 0.01;  // m; shorter pushes are within estimation error
  // stop a push one blade thickness short of the next known object or wall (our choice, see
  // above); false runs it up to contact (the ablation `candidates.blade_margin = false`)
  bool blade_margin = true;
  // drop pushes that moved nothing before (PolicyMemory::futile, policy.hpp; our addition);
  // false repeats them (the ablation `candidates.futile_memory = false`)
  bool futile_memory = true;
};

std::vector<PushAction> candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                         const CandidateOptions& options = {});

}  // namespace laxray
