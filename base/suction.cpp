#include "laxray/base/suction.hpp"

#include <algorithm>

#include "laxray/base/camera.hpp"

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

}  // namespace laxray
