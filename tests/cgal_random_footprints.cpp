// The random-footprint occluder family (tools/random_footprints.hpp) against CGAL's exact
// Boolean operations: every piece is strictly convex, the pieces tile the drawn outline (their
// exact union is the outline, their areas add up to its area, no two overlap), and scenes made
// of them are valid, seeded and placed as one rigid shape per occluder.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <list>
#include <map>
#include <vector>

#include "laxray/base/geometry.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/tools/dataset.hpp"
#include "laxray/tools/random_footprints.hpp"

using namespace laxray;

namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;

Polygon to_cgal(const std::vector<Vec2>& p) {
  Polygon out;
  for (const Vec2& v : p) out.push_back(K::Point_2(v.x, v.z));
  return out;
}

// the flat vertex list, as doubles
std::vector<double> coords(const std::vector<Vec2>& v) {
  std::vector<double> out;
  for (const Vec2& p : v) {
    out.push_back(p.x);
    out.push_back(p.z);
  }
  return out;
}

double piece_area_sum(const OccluderShape& s) {
  double a = 0;
  for (const auto& p : s.pieces) a += polygon_area({p.data(), p.size()});
  return a;
}

}  // namespace

TEST_CASE("random footprints: convex pieces that tile the drawn outline", "[random_footprints]") {
  RandomFootprintPrior prior;
  int non_convex = 0, multi_piece = 0;
  for (uint64_t k = 0; k < 300; ++k) {
    INFO("draw " << k);
    // the outline and the shape from the same stream state
    Rng a(stream_key(77, {k})), b(stream_key(77, {k}));
    bool convex = false;
    const std::vector<Vec2> outline = random_footprint_outline(prior, a, &convex);
    const OccluderShape shape = draw_random_footprint(prior, b);
    if (outline.size() < 3) continue;  // the draw redrew this one; nothing to compare
    const Polygon poly = to_cgal(outline);
    if (!poly.is_simple()) continue;  // likewise (a star with a gap above pi)
    REQUIRE(poly.is_counterclockwise_oriented());
    non_convex += convex ? 0 : 1;
    multi_piece += shape.pieces.size() > 1 ? 1 : 0;
    CHECK(shape.kind == ObjectKind::kPolygon);
    CHECK(shape.height >= prior.height_min);
    CHECK(shape.height <= prior.height_max);
    for (const auto& p : shape.pieces) CHECK(polygon_is_convex_ccw({p.data(), p.size()}));
    // areas add up, and the exact union of the pieces is the outline (symmetric difference 0)
    CHECK(piece_area_sum(shape) == Approx(polygon_area({outline.data(), outline.size()})));
    std::list<PolygonWithHoles> joined;
    std::vector<Polygon> parts;
    for (const auto& p : shape.pieces) parts.push_back(to_cgal(p));
    CGAL::join(parts.begin(), parts.end(), std::back_inserter(joined));
    REQUIRE(joined.size() == 1);
    CHECK(joined.front().number_of_holes() == 0);
    std::list<PolygonWithHoles> diff;
    CGAL::symmetric_difference(joined.front(), PolygonWithHoles(poly), std::back_inserter(diff));
    double diff_area = 0;
    for (const auto& d : diff) diff_area += CGAL::to_double(d.outer_boundary().area());
    CHECK(std::abs(diff_area) < 1e-12);
    // interiors disjoint: no two pieces overlap beyond touching
    for (size_t i = 0; i < shape.pieces.size(); ++i)
      for (size_t j = i + 1; j < shape.pieces.size(); ++j)
        CHECK_FALSE(polygons_overlap({shape.pieces[i].data(), shape.pieces[i].size()},
                                     {shape.pieces[j].data(), shape.pieces[j].size()}, 1e-9));
  }
  // the family is what it says: non-convex outlines, cut into several pieces
  CHECK(non_convex > 100);
  CHECK(multi_piece > 80);
}

TEST_CASE("random footprints: seeded scenes, one rigid shape per occluder", "[random_footprints]") {
  GeneratorConfig g;
  g.occluders = 8;
  g.max_visible_fraction = 1.0;
  const OccluderDraw draw = random_footprint_draw(RandomFootprintPrior{});
  const Scene a = generate_scene(g, 5, draw), b = generate_scene(g, 5, draw);
  REQUIRE(a.model.object_count() == b.model.object_count());
  CHECK(coords(a.model.footprint) == coords(b.model.footprint));
  CHECK(a.state.x == b.state.x);
  CHECK(a.state.z == b.state.z);
  // more objects than occluders + target: some occluders are several touching pieces
  int pieces = 0;
  for (size_t i = 0; i < a.model.object_count(); ++i)
    pieces += a.model.kind[i] == ObjectKind::kPolygon ? 1 : 0;
  CHECK(pieces >= 8);
  CHECK(generate_scene(g, 6, draw).state.x != a.state.x);
  // the paper's draw is generate_scene's own
  const Scene p = generate_scene(g, 5), q = generate_scene(g, 5, draw_paper_occluder);
  CHECK(coords(p.model.footprint) == coords(q.model.footprint));
  CHECK(p.state.x == q.state.x);
}

TEST_CASE("random footprints: bad priors and family names are errors", "[random_footprints]") {
  RandomFootprintPrior p;
  p.diameter_min = 0.2;
  CHECK_THROWS_WITH(validate_random_footprint_prior(p), Catch::Contains("diameter_min"));
  p = {};
  p.vertices_min = 3;
  CHECK_THROWS_WITH(validate_random_footprint_prior(p), Catch::Contains("vertices_min"));
  p = {};
  p.star_inner = 1.0;
  CHECK_THROWS_WITH(random_footprint_draw(p), Catch::Contains("star_inner"));
  CHECK_THROWS_WITH(dataset_config_for_family("boxes", "--family"),
                    Catch::Contains("--family") && Catch::Contains("boxes"));
  const DatasetConfig rf = dataset_config_for_family("random_footprints", "--family");
  CHECK(rf.family == OccluderFamily::kRandomFootprints);
  CHECK(rf.test_family == OccluderFamily::kPaper);
  // the test split is Table I's occluders: the bench generator's own families
  CHECK(rf.test_generator.objects.cylinder_sides == GeneratorConfig{}.objects.cylinder_sides);
  CHECK(rf.test_generator.objects.cuboid_side_max == GeneratorConfig{}.objects.cuboid_side_max);
}
