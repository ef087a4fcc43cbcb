#pragma once
// The candidate pick-and-places of one observation (docs/stacked.md, "Policies"): which seen
// objects the suction tool may lift, and where it may set them down, judged from the
// observation alone. Each object's body is estimated as an upright box: its seen lateral extent
// and nearest seen surface (perception/objects.hpp), the paper's depth assumption behind it (as
// deep as it is wide) unless its top face is seen deeper than 1 cm (then the top face's far
// edge), its top the highest seen point and its base the lowest seen point.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/camera.hpp"
#include "laxray/base/geometry.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/pick_place_options.hpp"

namespace laxray {

// DAR's area reduction of a pick-and-place on a 1D distribution: the mass under the picked
// object's mask columns (it leaves them) less the mass under the columns its placed box would
// show in (placed_columns)
double pick_place_area_reduction(const ObjectEstimate& picked, const std::vector<uint8_t>& placed,
                                 const std::vector<double>& p);

// one seen object's estimated body: an upright box [x_min, x_max] x [z_front, z_back] from
// y = base to y = top
struct BodyEstimate {
  uint8_t label = kNoObject;
  double x_min = 0, x_max = 0, z_front = 0, z_back = 0, base = 0, top = 0;
  double height() const { return top - base; }
};

// the bodies of est.objects (same order), their bases from the lowest back-projected mask pixel
std::vector<BodyEstimate> estimate_bodies(const Observation& obs, const SceneEstimate& est);

// does body `upper` rest on `lower` (or higher up on it), as seen: their boxes overlap in the
// floor plane and upper's base is at least lower's top less the tolerance
bool seen_resting_on(const BodyEstimate& upper, const BodyEstimate& lower, double tolerance);

// a candidate with what a policy predicts of it: the placed box and its base
struct PickPlaceCandidate {
  PickPlaceAction action;
  BodyEstimate placed;  // the picked body's box where it lands
};

// Every candidate, in a fixed order: picked label ascending; for each, the floor spots (a grid
// of floor_x x floor_z box centres over the interior, z outer, x inner) then the tops of the
// other objects (label ascending). A candidate is kept when (1) nothing seen rests on the
// picked object, (2) the landing holds on the estimates (inside the walls with the blade's
// clearance at the sides; on a support: the box within its top face less `margin`, the top under
// the shelf; no overlap, `margin` apart, with any other body or the seen target whose height
// range meets its own) and (3) the swept volume of the estimated body is seen free
// (base/suction.hpp).
// Why a move is not a candidate: the first of the checks above that fails (a diagnostic's
// census; the policies only need the candidates)
enum class PlaceCheck {
  kOk,
  kNotSeen,      // no estimated body with that label (or one of no height)
  kCovered,      // (1) something seen rests on it
  kNoSupport,    // the support is not a seen body, the object itself or resting on it
  kWalls,        // (2) outside the walls (no floor spot fits)
  kShelfHeight,  // (2) its top above the shelf
  kSupportFace,  // (2) not within the support's top face less the margin
  kOverlap,      // (2) meets another body or the seen target
  kUnseen,       // (3) the swept volume is not seen free
};
const char* place_check_name(PlaceCheck c);
struct PlaceRejection {
  uint8_t label = kNoObject, onto = kNoObject;
  double dx = 0, dz = 0;
  PlaceCheck why = PlaceCheck::kOk;
};
// `rejected`, when given, receives every move considered and refused (an unpickable object
// once, with onto 0)
std::vector<PickPlaceCandidate> pick_place_candidates(
    const Observation& obs, const SceneEstimate& est, const PickPlaceOptions& options,
    std::vector<PlaceRejection>* rejected = nullptr);

// the checks of pick_place_candidates on any move: its estimated body moved by (dx, dz) onto
// `onto` (the first check that fails, or kOk)
PlaceCheck check_pick_place(const Observation& obs, const SceneEstimate& est,
                            const PickPlaceOptions& options, const PickPlaceAction& action);

// the image columns the placed body would show in (1 per column; obs's width): pixels where
// its box lies in front of the observed surface or where the picked object is seen now
std::vector<uint8_t> placed_columns(const Observation& obs, const PickPlaceCandidate& c);

// The pixels whose rays meet c's placed box (its estimated box where it lands): `visit(p, u,
// t_in)` for each (pixel index, column, the ray's entry distance), column by column, top row
// first; a visit that returns true ends its column. Returns the box's screen rectangle.
PixelRect for_each_placed_pixel(const Camera& camera, int width, const PickPlaceCandidate& c,
                                const std::function<bool(size_t, int, double)>& visit);

// Futile pick-and-places (as candidates.futile_memory does for pushes): one after which the
// picked object's mask stayed the same (its columns and pixel count: the engine refused it as
// covered, unseen or blocked) is not chosen again while that mask stays the same; a failed
// restack is not tried again onto the same support, from anywhere, while the support's mask
// stays the same.
struct PickPlaceMemory {
  struct Attempt {
    PickPlaceAction action;
    int u_min = 0, u_max = 0, pixels = 0;  // the picked object's mask when it was chosen
    int onto_u_min = 0, onto_u_max = 0, onto_pixels = 0;  // the support's (0s: the floor)
  };
  bool has_last = false;
  Attempt last;
  std::vector<Attempt> futile;
  // where each moved object was seen before each of its moves in this search (label, the
  // estimate's lateral centre and seen front), for the revisit rule (revisits)
  struct Visit {
    uint8_t label = kNoObject;
    double x = 0, z = 0;
  };
  std::vector<Visit> visited;
  // remember where `label` stands now (it is about to be moved)
  void visit(uint8_t label, const SceneEstimate& est);
  // would moving `label` by (dx, dz) set it within `radius` (lateral centre and seen front) of
  // a place it was seen at before one of its earlier moves? (never, with radius 0)
  bool revisits(uint8_t label, double dx, double dz, double radius, const SceneEstimate& est) const;
  // at a new observation: was the last one futile? drop those whose object's mask changed
  void update(const SceneEstimate& est);
  bool is_futile(const PickPlaceAction& a, const SceneEstimate& est) const;
  // the decision's pick-and-place (or none: a push was chosen)
  void remember(const PickPlaceAction* chosen, const SceneEstimate& est);
  // state keys "pick_place_last" (0 or 10 numbers), "pick_place_futile" (10 per attempt) and
  // "pick_place_visited" (3 per place: label, x, z)
  void save(std::map<std::string, std::vector<double>>& state) const;
  void restore(const std::map<std::string, std::vector<double>>& state, const std::string& source);
  static const std::vector<std::string>& keys();
};

// the box's four corners, counter-clockwise in the floor plane
std::vector<Vec2> box_footprint(const BodyEstimate& b);

}  // namespace laxray
