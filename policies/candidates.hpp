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
#include "laxray/base/options.hpp"
#include "laxray/perception/objects.hpp"

namespace laxray {

struct CandidateOptions {
  double blade_height = 0.02;       // m above the floor: low, so objects slide, not topple
  double min_push_distance = 0.01;  // m; shorter pushes are within estimation error
  // true stops a push one blade thickness short of the next known object or wall (our earlier
  // protocol, `candidates.blade_margin = true`); false runs it up to contact (the paper's)
  bool blade_margin = false;
  // true drops pushes that moved nothing before (SearchMemory::futile, search_memory.hpp; our
  // earlier protocol, `candidates.futile_memory = true`); false gives no policy a memory the paper
  // does not give it (the paper's)
  bool futile_memory = false;
  // true: M-DAR and Gupta-2013 also skip pushes that would cover a partly seen target more
  // (our reading); false: only DAR does, as §IV-B states the rule for DAR
  bool baseline_cover_rule = true;
  // How far a push may run (§IV-B: "until it collides either with another object or the
  // shelf"): kBoxes, the gap between the estimated 3-D boxes whose depth ranges overlap (ours,
  // the default); kMasks, the gap in the image between the pushed object's mask and the next
  // seen mask (an object or the seen target) in the same rows, whatever its depth, measured at
  // the pushed object's seen front (the text read in image space: what a policy sees)
  enum class Distance { kBoxes, kMasks };
  Distance distance = Distance::kBoxes;
  // The blade's slot (§IV-B: "available space to both insert the blade and push the object"):
  // how deep it must be free, from the opening to the object's seen front (kFront), its
  // estimated mid-depth (kMid, ours, the default) or its estimated back (kBack), and how wide,
  // in blade thicknesses
  enum class SlotDepth { kFront, kMid, kBack };
  SlotDepth slot_depth = SlotDepth::kMid;
  double slot_width = 1.0;
  // Ties (the paper names none): among pushes whose scores agree within 1e-12, the first in
  // candidate order (label order, and for each object the push to +x before the push to -x:
  // ours) or the last. area_ties is DAR's, M-DAR's and Gupta-2013's (their area reduction);
  // scan_ties is Scan's, for its pushes of equal distance and for its first side when both
  // halves of the image show as many object pixels (first: towards +x)
  enum class Ties { kFirst, kLast };
  Ties area_ties = Ties::kFirst;
  Ties scan_ties = Ties::kFirst;
  // M-DAR when its best push undoes its last (the same object pushed back the other way; the
  // paper gives M-DAR no memory and says nothing of it): kAllow takes it (ours), kNextBest the
  // best other push (the undo only when it is the one push left)
  enum class MdarUndo { kAllow, kNextBest };
  MdarUndo mdar_undo = MdarUndo::kAllow;
};

// its keys (a scenario's "candidates" object, every policy's keywords, docs/options.md)
const OptionTable<CandidateOptions>& candidate_option_table();

// A push with the blade in the slot [slot_x0, slot_x1] at depth q_z (shelf frame, blade_height
// above the object's bottom face at `base`: 0 on the floor), moving the object `distance`
// (signed, along x): its camera-frame blade point and the predicted image shift of a point at
// half the object's height `y_top` above its base (0 when either end does not project). Built
// for pushes that come from a geometric model rather than from a mask (the optimum's
// true-state pushes, belief's sampled shelves).
PushAction blade_push_action(const Camera& camera, uint8_t label, int side, double slot_x0,
                             double slot_x1, double q_z, double distance, double y_top,
                             const CandidateOptions& options, double base = 0.0);

std::vector<PushAction> candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                         const CandidateOptions& options = {});

// `push` half as far (its image shift halved too), or false when that is shorter than
// options.min_push_distance: belief's half pushes, and the optimum's copies of them
bool half_push(const PushAction& push, const CandidateOptions& options, PushAction& half);

}  // namespace laxray
