// CGAL lives in this translation unit only (its headers cost ~30 s to compile): the convex hull
// and the optimal convex partition, on Epick (exact predicates; both only select and order the
// input points, they construct none).
#include "laxray/tools/random_footprints.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Partition_traits_2.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/partition_2.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <list>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/base/geometry.hpp"

namespace laxray {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Partition_traits_2<Kernel>;
using CgalPoint = Traits::Point_2;
using CgalPolygon = Traits::Polygon_2;

std::vector<Vec2> to_vec2(const CgalPolygon& p) {
  std::vector<Vec2> out;
  for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v) out.push_back({v->x(), v->y()});
  return out;
}

// a convex hull of points in a disc, or a star polygon around its centre (CCW, simple)
std::vector<Vec2> draw_outline(const RandomFootprintPrior& prior, Rng& rng, bool& convex) {
  convex = rng.uniform() < prior.convex_probability;
  const double radius = 0.5 * rng.uniform(prior.diameter_min, prior.diameter_max);
  const int n = static_cast<int>(rng.uniform_int(prior.vertices_min, prior.vertices_max));
  if (convex) {
    // n points uniform in the disc (sqrt for uniform area), then their hull
    std::vector<CgalPoint> points, hull;
    for (int i = 0; i < n; ++i) {
      const double a = rng.uniform(0, 2 * M_PI), r = radius * std::sqrt(rng.uniform());
      points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    CGAL::convex_hull_2(points.begin(), points.end(), std::back_inserter(hull));
    std::vector<Vec2> out;
    for (const CgalPoint& p : hull) out.push_back({p.x(), p.y()});
    return out;
  }
  // n sorted angles, radii in [star_inner, 1] of the disc's: star-shaped around the centre,
  // so simple; counter-clockwise in (x, z) as the angle grows
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(rng.uniform(0, 2 * M_PI));
  std::sort(angles.begin(), angles.end());
  std::vector<Vec2> out;
  for (double a : angles) {
    const double r = radius * rng.uniform(prior.star_inner, 1.0);
    out.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return out;
}

// the pieces of a simple CCW polygon: itself when convex, else CGAL's optimal convex partition
std::vector<std::vector<Vec2>> convex_pieces(const std::vector<Vec2>& outline) {
  if (polygon_is_convex_ccw({outline.data(), outline.size()})) return {outline};
  CgalPolygon polygon;
  for (const Vec2& p : outline) polygon.push_back(CgalPoint(p.x, p.z));
  if (!polygon.is_simple() || !polygon.is_counterclockwise_oriented()) return {};
  std::list<CgalPolygon> parts;
  CGAL::optimal_convex_partition_2(polygon.vertices_begin(), polygon.vertices_end(),
                                   std::back_inserter(parts), Traits());
  std::vector<std::vector<Vec2>> pieces;
  for (const CgalPolygon& part : parts) pieces.push_back(to_vec2(part));
  return pieces;
}

bool all_strictly_convex(const std::vector<std::vector<Vec2>>& pieces) {
  if (pieces.empty()) return false;
  for (const auto& p : pieces)
    if (!polygon_is_convex_ccw({p.data(), p.size()})) return false;
  return true;
}

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw Error("random footprints: " + field + " " + rule);
}

}  // namespace

void validate_random_footprint_prior(const RandomFootprintPrior& p) {
  require(p.convex_probability >= 0 && p.convex_probability <= 1, "convex_probability",
          "must be in [0, 1]");
  require(p.diameter_min > 0 && p.diameter_max >= p.diameter_min, "diameter_min/diameter_max",
          "must satisfy 0 < min <= max");
  require(p.height_min > 0 && p.height_max >= p.height_min, "height_min/height_max",
          "must satisfy 0 < min <= max");
  require(p.vertices_min >= 4 && p.vertices_max >= p.vertices_min && p.vertices_max <= 64,
          "vertices_min/vertices_max", "must satisfy 4 <= min <= max <= 64");
  require(p.star_inner > 0 && p.star_inner < 1, "star_inner", "must be in (0, 1)");
}

std::vector<Vec2> random_footprint_outline(const RandomFootprintPrior& prior, Rng& rng,
                                           bool* convex) {
  bool c = false;
  std::vector<Vec2> outline = draw_outline(prior, rng, c);
  if (convex) *convex = c;
  return outline;
}

OccluderShape draw_random_footprint(const RandomFootprintPrior& prior, Rng& rng) {
  validate_random_footprint_prior(prior);
  // redraw (from the same stream) the rare outline whose hull has fewer than 3 points or whose
  // pieces have collinear vertices; bounded, so a bad prior cannot loop forever
  for (int attempt = 0; attempt < 100; ++attempt) {
    bool convex = false;
    const std::vector<Vec2> outline = draw_outline(prior, rng, convex);
    const double height = rng.uniform(prior.height_min, prior.height_max);
    if (outline.size() < 3) continue;
    std::vector<std::vector<Vec2>> pieces = convex_pieces(outline);
    if (!all_strictly_convex(pieces)) continue;
    OccluderShape shape;
    shape.kind = ObjectKind::kPolygon;
    shape.pieces = std::move(pieces);
    shape.height = height;
    return shape;
  }
  throw Error("random footprints: no valid shape in 100 draws (vertices or sizes too extreme)");
}

OccluderDraw random_footprint_draw(const RandomFootprintPrior& prior) {
  validate_random_footprint_prior(prior);
  return [prior](const GeneratorConfig&, Rng& rng) { return draw_random_footprint(prior, rng); };
}

}  // namespace laxray
