#pragma once
// The suction tool's swept volume and the seen-free test of a pick-and-place (docs/stacked.md,
// "Suction pick-and-place"). Observation side: a policy calls these with the geometry it
// estimates, the simulator with the true geometry against the last observation.
//
// The tool lifts the object straight up until its top is one blade thickness below the shelf's
// top board, carries it horizontally in that band (y in [H - c - h, H - c]; H the shelf height,
// c the blade thickness, h the object's height) to above the place, and lowers it straight down.
// It reaches in from the opening at the band's height, so the band's volume is the convex hull
// of the footprint at the pick and at the place and of both slid towards the opening to z = 0.
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/geometry.hpp"
#include "laxray/base/observation.hpp"

namespace laxray {

// one convex piece of a swept volume: a world footprint (CCW) extruded from y = base to
// y = base + height
struct SweptPiece {
  std::vector<Vec2> footprint;
  double base = 0, height = 0;
};

// The volume a pick-and-place sweeps: the lift column (over the footprint at the pick, from the
// object's top to the band's top), the band hull, and the lowering column (over the footprint at
// the place, from its new base to the band's top). `footprint` is the object's world footprint
// at the pick, `base` its bottom's y there, `height` its height; the place is the footprint
// translated by `translation` with its bottom at `new_base`. Columns of no height are left out.
std::vector<SweptPiece> pick_place_sweep(PolygonView footprint, double base, double height,
                                         Vec2 translation, double new_base, const Shelf& shelf,
                                         double blade_thickness);

// the seen-free test's tolerance: a piece may reach 1 mm past the observed surface (it touches
// the surface it lands on)
constexpr double kSeenFreeTolerance = 0.001;

// Whether the pieces lie in space the observation saw to be free: no piece projects outside the
// image (every vertex in front of the camera and within it), and for every pixel whose centre
// ray meets a piece, the observed depth there is valid (> 0) and the piece's exit depth along
// the ray is at most the observed depth + `tolerance`. The rays are obs.camera's.
bool seen_free(const Observation& obs, const std::vector<SweptPiece>& pieces,
               double tolerance = kSeenFreeTolerance);
// The same with the picked object's own body counted as free where the observation shows that
// body: at a pixel labelled `own_label` whose ray meets `own_body`, a piece may reach to where
// the ray leaves the body (plus the tolerance). The space the object fills is the object, which
// the tool carries away; without this, a place its old body hides, or a band an object taller
// than half the band's top reaches into, could never be seen free. The simulator passes the
// true body; a policy passes its estimate.
bool seen_free(const Observation& obs, const std::vector<SweptPiece>& pieces,
               const SweptPiece& own_body, uint8_t own_label,
               double tolerance = kSeenFreeTolerance);

// The ray through every pixel of one camera (PinholeCamera::ray_direction's doubles, computed
// once), shared by the SeenFreeFields of every observation that camera takes.
struct PixelRays {
  explicit PixelRays(const Camera& camera);
  PinholeCamera camera;
  std::vector<double> x, y, z;  // (height x width) the ray directions' components
};

// Seen-free answers remembered across the observations of one search (a planner's states, a
// SeenFreeField on each): a piece's answer depends only on the piece (its footprint, base and
// height, the own body and label, the tolerance) and on the depth and labels of the pixels of
// its screen rectangle, so an answer found on one observation is given on another whose pixels
// there are the same, byte for byte (compared). Keeps the last kKept answers of each piece.
// Every observation it serves must be of one camera (a field of another camera is refused).
// Not thread-safe.
class SeenFreeMemo {
 public:
  static constexpr size_t kKept = 4;

  // pieces tested pixel by pixel, and answered from the memo (the benchmark's counters)
  long pieces_tested() const { return tested_; }
  long pieces_remembered() const { return remembered_; }

 private:
  friend class SeenFreeField;
  struct Answer {
    std::shared_ptr<const Observation> seen;  // the observation it was found on
    bool free = false;
  };
  struct KeyHash {
    size_t operator()(const std::vector<double>& k) const;
  };
  struct KeyEqual {
    bool operator()(const std::vector<double>& a, const std::vector<double>& b) const;
  };
  std::unordered_map<std::vector<double>, std::vector<Answer>, KeyHash, KeyEqual> answers_;
  std::unique_ptr<Camera> camera_;  // the camera of its fields' observations (the first one's)
  long tested_ = 0, remembered_ = 0;
};

// One observation prepared for many seen-free tests: a planner tests every place of every object
// against one state's observation. Its answers are seen_free's, bit for bit: the same arithmetic
// per pixel (the rays precomputed, each side's origin term once per piece, a row of pixels at a
// time), a certificate that passes whole tiles of pixels without changing any answer, and
// answers remembered (SeenFreeMemo: the lift column is the same in every place of one object,
// and a state's child shows most pixels as it does). `rays` must be obs.camera's and outlive the
// field. Not thread-safe.
class SeenFreeField {
 public:
  // with a memo of its own (`obs` must outlive the field)
  SeenFreeField(const PixelRays& rays, const Observation& obs);
  // with a memo shared with the fields of other observations (kept there with the answers found
  // on it; `memo` must outlive the field)
  SeenFreeField(const PixelRays& rays, std::shared_ptr<const Observation> obs, SeenFreeMemo& memo);

  bool seen_free(const std::vector<SweptPiece>& pieces,
                 double tolerance = kSeenFreeTolerance) const;
  bool seen_free(const std::vector<SweptPiece>& pieces, const SweptPiece& own_body,
                 uint8_t own_label, double tolerance = kSeenFreeTolerance) const;

  const SeenFreeMemo& memo() const { return *memo_; }

 private:
  // the checks of the camera, and the tiles' nearest depths
  void prepare();
  bool pieces_free(const std::vector<SweptPiece>& pieces, const SweptPiece* own, uint8_t own_label,
                   double tolerance) const;
  bool piece_free(const SweptPiece& piece, const PixelRect& rect, const Prism* own,
                  uint8_t own_label, double tolerance) const;
  struct PreparedPiece;
  bool pixels_free(const PreparedPiece& piece, const PixelRect& rect, const Prism* own,
                   uint8_t own_label, double tolerance) const;
  double tile_exit_bound(const PreparedPiece& piece, int u0, int u1, int v0, int v1) const;
  // whether the remembered answer's pixels are this observation's over `rect`
  bool same_pixels(const Observation& other, const PixelRect& rect) const;

  static constexpr int kTile = 8;  // pixels a side of the tiles the certificate covers

  const PixelRays& rays_;
  std::shared_ptr<const Observation> seen_;  // (not owned with a memo of its own)
  const Observation& obs_;
  std::unique_ptr<SeenFreeMemo> own_memo_;  // when no memo is given
  SeenFreeMemo* memo_;
  mutable std::vector<double> near_, far_;  // (width) a row's ray spans
  int tiles_u_ = 0;
  std::vector<double> tile_nearest_;  // (tiles) the nearest seen depth, -1 where one is missing
};

}  // namespace laxray
