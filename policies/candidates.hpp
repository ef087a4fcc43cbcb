#pragma once
// Candidate pushes (paper §IV-B): for each visible object up to two, one from each edge of its
// mask, where the blade fits beside the object (and on its way in from the shelf opening) and
// the object has room to move. The distance is how far the object can go until it would touch
// another observed object (or the seen target) or a wall: the paper's "distance the object can
// be pushed until it collides either with another object or the shelf". Our earlier protocol
// stopped one blade thickness short (`blade_margin`); pushes never run into known things.
#include <cstdint>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/perception/objects.hpp"

namespace laxray {

struct CandidateOptions {
  double blade_height = 0.02;       // m above the floor: low, so objects slide, not topple
  double min_push_distance = 0.01;  // m; shorter pushes are within estimation error
  // true stops a push one blade thickness short of the next known object or wall (our earlier
  // protocol, `candidates.blade_margin = true`); false runs it up to contact (the paper's)
  bool blade_margin = false;
  // true drops pushes that moved nothing before (PolicyMemory::futile, policy.hpp; our earlier
  // protocol, `candidates.futile_memory = true`); false gives no policy a memory the paper
  // does not give it (the paper's)
  bool futile_memory = false;
};

std::vector<PushAction> candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                         const CandidateOptions& options = {});

}  // namespace laxray
