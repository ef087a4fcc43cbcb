#include "laxray/base/suction.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"

namespace laxray {

std::vector<SweptPiece> pick_place_sweep(PolygonView footprint, double base, double height,
                                         Vec2 translation, double new_base, const Shelf& shelf,
                                         double blade_thickness) {
  const double band_top = shelf.height - blade_thickness;
  const double band_base = band_top - height;
  std::vector<Vec2> pick(footprint.v, footprint.v + footprint.n), place;
  for (const Vec2& p : pick) place.push_back(p + translation);

  // the band: both footprints and their copies slid towards the opening until their fronts
  // reach z = 0 (the tool's reach from the opening), one convex hull
  std::vector<Vec2> band;
  for (const std::vector<Vec2>* fp : {&pick, &place}) {
    double front = kInf;
    for (const Vec2& p : *fp) front = std::min(front, p.z);
    for (const Vec2& p : *fp) {
      band.push_back(p);
      band.push_back({p.x, p.z - front});
    }
  }

  std::vector<SweptPiece> out;
  // the lift column from the object's top up to the band's top
  const double top = base + height;
  if (band_top > top) out.push_back({pick, top, band_top - top});
  std::vector<Vec2> hull = convex_hull(std::move(band));
  // a prism has at most Prism::kMaxSides sides: a hull with more becomes its bounding box (a
  // superset, so the tests stay on the safe side)
  if (hull.size() > static_cast<size_t>(Prism::kMaxSides)) {
    const Box2 b = polygon_bounds({hull.data(), hull.size()});
    hull = {{b.min_x, b.min_z}, {b.max_x, b.min_z}, {b.max_x, b.max_z}, {b.min_x, b.max_z}};
  }
  out.push_back({std::move(hull), band_base, height});
  // the lowering column from the band's top down to the new base
  if (band_top > new_base) out.push_back({std::move(place), new_base, band_top - new_base});
  return out;
}

namespace {

// every vertex of the piece in front of the camera and inside the image
bool piece_in_image(const PinholeCamera& cam, const SweptPiece& piece) {
  const Camera& k = cam.intrinsics;
  for (const Vec2& p : piece.footprint)
    for (double y : {piece.base, piece.base + piece.height}) {
      const double w[3] = {p.x, y, p.z};
      double u = 0, v = 0;
      if (!cam.project(w, u, v)) return false;
      if (!(u >= 0 && u <= k.width && v >= 0 && v <= k.height)) return false;
    }
  return true;
}

}  // namespace

namespace {

// seen_free's pixels; `own` (or null) is the picked body counted as free at pixels of `own_label`
bool pieces_seen_free(const Observation& obs, const std::vector<SweptPiece>& pieces,
                      const SweptPiece* own, uint8_t own_label, double tolerance) {
  const PinholeCamera cam(obs.camera);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const int W = obs.width();
  Prism own_prism;
  const bool with_own = own != nullptr && own->footprint.size() >= 3 && own->height > 0;
  if (with_own)
    own_prism = make_prism({own->footprint.data(), own->footprint.size()}, own->height, own->base);
  for (const SweptPiece& piece : pieces) {
    if (piece.footprint.size() < 3 || !(piece.height > 0)) continue;
    if (!piece_in_image(cam, piece)) return false;
    const PolygonView fp{piece.footprint.data(), piece.footprint.size()};
    const Prism prism = make_prism(fp, piece.height, piece.base);
    const PixelRect r = prism_screen_rect(cam, fp, piece.height, piece.base);
    // every pixel whose centre ray meets the piece: seen, and the piece ends before the surface
    for (int v = r.v0; v < r.v1; ++v)
      for (int u = r.u0; u < r.u1; ++u) {
        double d[3];
        cam.ray_direction(u, v, d);
        const RaySpan span = ray_prism_span(prism, o, d);
        if (!span.hit()) continue;
        const size_t p = static_cast<size_t>(v) * W + u;
        const float seen = obs.depth[p];
        if (!(seen > 0)) return false;
        double limit = static_cast<double>(seen);
        // where the surface seen is the picked body, the body's far side bounds the free space
        if (with_own && p < obs.labels.size() && obs.labels[p] == own_label) {
          const RaySpan body = ray_prism_span(own_prism, o, d);
          if (body.hit()) limit = std::max(limit, body.t_out);
        }
        if (span.t_out > limit + tolerance) return false;
      }
  }
  return true;
}

}  // namespace

bool seen_free(const Observation& obs, const std::vector<SweptPiece>& pieces, double tolerance) {
  return pieces_seen_free(obs, pieces, nullptr, kNoObject, tolerance);
}

bool seen_free(const Observation& obs, const std::vector<SweptPiece>& pieces,
               const SweptPiece& own_body, uint8_t own_label, double tolerance) {
  return pieces_seen_free(obs, pieces, &own_body, own_label, tolerance);
}

PixelRays::PixelRays(const Camera& k) : camera(k) {
  const size_t n = static_cast<size_t>(k.width) * k.height;
  x.resize(n);
  y.resize(n);
  z.resize(n);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      double d[3];
      camera.ray_direction(u, v, d);
      const size_t p = static_cast<size_t>(v) * k.width + u;
      x[p] = d[0];
      y[p] = d[1];
      z[p] = d[2];
    }
}

SeenFreeField::SeenFreeField(const PixelRays& rays, const Observation& obs)
    : rays_(rays),
      seen_(std::shared_ptr<void>(), &obs),
      obs_(obs),
      own_memo_(std::make_unique<SeenFreeMemo>()),
      memo_(own_memo_.get()) {
  prepare();
}

SeenFreeField::SeenFreeField(const PixelRays& rays, std::shared_ptr<const Observation> seen,
                             SeenFreeMemo& memo)
    : rays_(rays), seen_(std::move(seen)), obs_(*seen_), memo_(&memo) {
  prepare();
}

void SeenFreeField::prepare() {
  const PixelRays& rays = rays_;
  const Observation& obs = obs_;
  if (!(rays.camera.intrinsics == obs.camera))
    throw Error("SeenFreeField: the rays are not of the observation's camera");
  if (!memo_->camera_) memo_->camera_ = std::make_unique<Camera>(obs.camera);
  if (!(*memo_->camera_ == obs.camera))
    throw Error("SeenFreeField: the memo holds answers for another camera");
  const size_t w = static_cast<size_t>(obs.width());
  near_.resize(w);
  far_.resize(w);
  // each tile's nearest seen depth, -1 when a pixel of it has none
  const int W = obs.width(), H = obs.height();
  tiles_u_ = (W + kTile - 1) / kTile;
  const int tiles_v = (H + kTile - 1) / kTile;
  tile_nearest_.assign(static_cast<size_t>(tiles_u_) * tiles_v, kInf);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float seen = obs.depth[static_cast<size_t>(v) * W + u];
      double& nearest = tile_nearest_[static_cast<size_t>(v / kTile) * tiles_u_ + u / kTile];
      nearest = seen > 0 && nearest > 0 ? std::min(nearest, static_cast<double>(seen)) : -1.0;
    }
}

bool SeenFreeField::seen_free(const std::vector<SweptPiece>& pieces, double tolerance) const {
  return pieces_free(pieces, nullptr, kNoObject, tolerance);
}

bool SeenFreeField::seen_free(const std::vector<SweptPiece>& pieces, const SweptPiece& own_body,
                              uint8_t own_label, double tolerance) const {
  return pieces_free(pieces, &own_body, own_label, tolerance);
}

size_t SeenFreeMemo::KeyHash::operator()(const std::vector<double>& k) const {
  return static_cast<size_t>(position_hash(k.data(), k.size()));
}

bool SeenFreeMemo::KeyEqual::operator()(const std::vector<double>& a,
                                        const std::vector<double>& b) const {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

namespace {

// a memo key: everything a piece's answer depends on besides the observation, bit for bit
void append_piece(std::vector<double>& key, const SweptPiece& piece) {
  key.push_back(piece.base);
  key.push_back(piece.height);
  key.push_back(static_cast<double>(piece.footprint.size()));
  for (const Vec2& p : piece.footprint) {
    key.push_back(p.x);
    key.push_back(p.z);
  }
}

}  // namespace

bool SeenFreeField::pieces_free(const std::vector<SweptPiece>& pieces, const SweptPiece* own,
                                uint8_t own_label, double tolerance) const {
  // pieces_seen_free's rule for the own body: used only when it is a solid
  const bool with_own = own != nullptr && own->footprint.size() >= 3 && own->height > 0;
  Prism own_prism;
  if (with_own)
    own_prism = make_prism({own->footprint.data(), own->footprint.size()}, own->height, own->base);
  std::vector<double> key;
  for (const SweptPiece& piece : pieces) {
    if (piece.footprint.size() < 3 || !(piece.height > 0)) continue;
    key.assign({tolerance, with_own ? 1.0 : 0.0});
    if (with_own) {
      key.push_back(own_label);
      append_piece(key, *own);
    }
    append_piece(key, piece);
    const PixelRect rect = prism_screen_rect(
        rays_.camera, {piece.footprint.data(), piece.footprint.size()}, piece.height, piece.base);
    std::vector<SeenFreeMemo::Answer>& answers = memo_->answers_[std::move(key)];
    bool free = false, found = false;
    for (size_t k = answers.size(); k-- > 0 && !found;)
      if (answers[k].seen == seen_ || same_pixels(*answers[k].seen, rect)) {
        found = true;
        free = answers[k].free;
      }
    if (found) {
      ++memo_->remembered_;
    } else {
      ++memo_->tested_;
      free = piece_free(piece, rect, with_own ? &own_prism : nullptr, own_label, tolerance);
      if (answers.size() == SeenFreeMemo::kKept) answers.erase(answers.begin());
      answers.push_back({seen_, free});
    }
    if (!free) return false;
  }
  return true;
}

// A piece ready for many rays from one origin: its prism and ray_prism_span's terms that do not
// depend on the ray (the caps' heights and each side's distance from the origin)
struct SeenFreeField::PreparedPiece {
  Prism prism;
  double bottom = 0, top = 0;  // the caps' y less the origin's
  bool between_caps = false;   // the origin's y within the caps (a level ray may meet it)
  double dist[Prism::kMaxSides];

  PreparedPiece(const SweptPiece& piece, const double o[3]) {
    prism = make_prism({piece.footprint.data(), piece.footprint.size()}, piece.height, piece.base);
    bottom = prism.base - o[1];
    top = prism.base + prism.height - o[1];
    between_caps = !(o[1] < prism.base || o[1] > prism.base + prism.height);
    for (int i = 0; i < prism.sides; ++i)
      dist[i] = prism.c[i] - (prism.nx[i] * o[0] + prism.nz[i] * o[2]);
  }
};

// The certificate of a tile of pixels: an upper bound of where every ray through a pixel centre
// of [u0, u1) x [v0, v1) leaves the piece (kInf when none is found). A ray leaves a prism at
// most where it crosses any one side it exits through (a side facing away from it) or its exit
// cap; such a side's crossing is dist / denom with denom affine in the pixel (the rays' direction
// is), so over the tile it is largest at a corner, where the side must face away at all four
// (denom > 1e-3: no grazing side, whose rounding could matter). The caps likewise.
double SeenFreeField::tile_exit_bound(const PreparedPiece& piece, int u0, int u1, int v0,
                                      int v1) const {
  const PixelRays& rays = rays_;
  const int W = obs_.width();
  const size_t corners[4] = {static_cast<size_t>(v0) * W + u0, static_cast<size_t>(v0) * W + u1 - 1,
                             static_cast<size_t>(v1 - 1) * W + u0,
                             static_cast<size_t>(v1 - 1) * W + u1 - 1};
  double bound = kInf;
  // the caps: the ray leaves through the farther of the two (rays neither level nor changing
  // direction inside the tile)
  {
    double worst = -kInf;
    int up = 0, down = 0;
    for (size_t c : corners) {
      const double dy = rays.y[c];
      up += dy > 1e-3;
      down += dy < -1e-3;
      worst = std::max(worst, std::max(piece.bottom / dy, piece.top / dy));
    }
    if (up == 4 || down == 4) bound = worst;
  }
  const Prism& p = piece.prism;
  for (int i = 0; i < p.sides; ++i) {
    double worst = -kInf;
    bool away = true;
    for (size_t c : corners) {
      const double denom = p.nx[i] * rays.x[c] + p.nz[i] * rays.z[c];
      away = away && denom > 1e-3;
      worst = std::max(worst, piece.dist[i] / denom);
    }
    if (away) bound = std::min(bound, worst);
  }
  return bound;
}

bool SeenFreeField::same_pixels(const Observation& other, const PixelRect& r) const {
  const Observation& mine = obs_;
  if (other.depth.size() != mine.depth.size() || other.labels.size() != mine.labels.size())
    return false;
  const size_t W = static_cast<size_t>(obs_.width());
  const bool labelled = mine.labels.size() == mine.depth.size();
  const size_t n = static_cast<size_t>(std::max(0, r.u1 - r.u0));
  for (int v = r.v0; v < r.v1; ++v) {
    const size_t row = static_cast<size_t>(v) * W + static_cast<size_t>(r.u0);
    if (std::memcmp(&mine.depth[row], &other.depth[row], n * sizeof(float)) != 0) return false;
    if (labelled && std::memcmp(&mine.labels[row], &other.labels[row], n) != 0) return false;
  }
  return true;
}

bool SeenFreeField::piece_free(const SweptPiece& piece, const PixelRect& r, const Prism* own,
                               uint8_t own_label, double tolerance) const {
  const PinholeCamera& cam = rays_.camera;
  if (!piece_in_image(cam, piece)) return false;
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const int W = obs_.width(), H = obs_.height();
  if (r.u0 >= r.u1 || r.v0 >= r.v1) return true;
  const PreparedPiece prepared(piece, o);
  // tile by tile: a tile whose exit bound (plus a margin far above any rounding of the
  // per-pixel spans) is before its nearest valid depth (plus the tolerance) passes every pixel
  // test, one with a missing depth never; the others are tested pixel by pixel, each run of them
  // along a row of tiles at once
  const int tu0 = r.u0 / kTile, tu1 = (r.u1 + kTile - 1) / kTile;
  for (int tv = r.v0 / kTile; tv * kTile < r.v1; ++tv) {
    const int v0 = std::max(r.v0, tv * kTile), v1 = std::min({H, tv * kTile + kTile, r.v1});
    int run = -1;  // the first tile of the current run of uncertified tiles
    for (int tu = tu0; tu <= tu1; ++tu) {
      bool certified = tu == tu1;  // (past the last tile: ends a run)
      if (!certified) {
        const double nearest = tile_nearest_[static_cast<size_t>(tv) * tiles_u_ + tu];
        if (nearest > 0) {
          const double bound =
              tile_exit_bound(prepared, tu * kTile, std::min(W, tu * kTile + kTile), tv * kTile,
                              std::min(H, tv * kTile + kTile));
          certified = bound < kInf && bound + 1e-9 * std::abs(bound) + 1e-9 <= nearest + tolerance;
        }
      }
      if (!certified && run < 0) run = tu;
      if (certified && run >= 0) {
        const PixelRect sub{std::max(r.u0, run * kTile), v0, std::min(r.u1, tu * kTile), v1};
        if (!pixels_free(prepared, sub, own, own_label, tolerance)) return false;
        run = -1;
      }
    }
  }
  return true;
}

bool SeenFreeField::pixels_free(const PreparedPiece& piece, const PixelRect& r, const Prism* own,
                                uint8_t own_label, double tolerance) const {
  const PinholeCamera& cam = rays_.camera;
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const int W = obs_.width();
  const Prism& prism = piece.prism;
  const int n = r.u1 - r.u0;
  double* tn = near_.data();
  double* tf = far_.data();
  const double level_near = piece.between_caps ? 0.0 : kInf;
  for (int v = r.v0; v < r.v1; ++v) {
    const size_t row = static_cast<size_t>(v) * W + r.u0;
    const double* dx = rays_.x.data() + row;
    const double* dy = rays_.y.data() + row;
    const double* dz = rays_.z.data() + row;
    // ray_prism_span for the row's rays, side by side: the same operations on the same doubles,
    // without branches (vectorised); a ray that misses keeps t_near = kInf (no hit)
    for (int k = 0; k < n; ++k) {
      const double ta = piece.bottom / dy[k], tb = piece.top / dy[k];
      const bool level = std::abs(dy[k]) < 1e-15;
      const double lo = ta > tb ? tb : ta, hi = ta > tb ? ta : tb;
      tn[k] = level ? level_near : (0.0 < lo ? lo : 0.0);
      tf[k] = level ? kInf : (hi < kInf ? hi : kInf);
    }
    for (int i = 0; i < prism.sides; ++i) {
      const double nx = prism.nx[i], nz = prism.nz[i], di = piece.dist[i];
      // a side level with the ray: the ray misses when its origin is outside the side
      const double flat_near = di < 0 ? kInf : 0.0;
      for (int k = 0; k < n; ++k) {
        const double denom = nx * dx[k] + nz * dz[k];
        const double t = di / denom;
        const bool flat = std::abs(denom) < 1e-15;
        const double entering = denom < 0 && tn[k] < t ? t : tn[k];
        tn[k] = flat ? (flat_near > tn[k] ? flat_near : tn[k]) : entering;
        tf[k] = !flat && !(denom < 0) && t < tf[k] ? t : tf[k];
      }
    }
    // the pixels whose ray meets the piece: seen, and the piece ends before the surface
    for (int k = 0; k < n; ++k) {
      if (tn[k] > tf[k] || !(tf[k] < kInf)) continue;
      const size_t p = row + static_cast<size_t>(k);
      const float seen = obs_.depth[p];
      if (!(seen > 0)) return false;
      double limit = static_cast<double>(seen);
      if (own != nullptr && p < obs_.labels.size() && obs_.labels[p] == own_label) {
        const double d[3] = {dx[k], dy[k], dz[k]};
        const RaySpan body = ray_prism_span(*own, o, d);
        if (body.hit()) limit = std::max(limit, body.t_out);
      }
      if (tf[k] > limit + tolerance) return false;
    }
  }
  return true;
}

}  // namespace laxray
