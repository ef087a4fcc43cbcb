#pragma once
// A family of occluders unlike the paper's: random extruded footprints, convex and
// non-convex, of varied sizes and heights, for training the learned perception away from
// Table I's cuboids and cylinders (the paper's network met FOSS's shapes out of its training
// distribution).
//   - convex: the convex hull (CGAL) of `vertices` points drawn uniformly in a disc;
//   - non-convex: a star-shaped polygon (`vertices` sorted angles, each at a radius drawn in
//     [star_inner, 1] of the disc's), cut into convex pieces by CGAL's optimal convex
//     partition; each piece is an object of the scene (engine/generator.hpp's OccluderShape).
// Every draw uses the generator's stream only (CGAL draws nothing), so scenes are the same on
// any machine.
#include "laxray/engine/generator.hpp"

namespace laxray {

struct RandomFootprintPrior {
  double convex_probability = 0.5;                  // else non-convex
  double diameter_min = 0.03, diameter_max = 0.11;  // m; the disc the vertices are drawn in
  double height_min = 0.05, height_max = 0.25;      // m
  int vertices_min = 4, vertices_max = 10;          // points drawn per shape
  double star_inner = 0.35;  // non-convex: least vertex radius, a fraction of the disc's
};

// Throws laxray::Error naming the field when a range is empty or out of bounds.
void validate_random_footprint_prior(const RandomFootprintPrior& prior);

// One shape. Pieces are strictly convex and counter-clockwise; their union is the drawn
// polygon (the hull, or the star polygon). `config` is unused (the prior gives every size).
OccluderShape draw_random_footprint(const RandomFootprintPrior& prior, Rng& rng);

// the draw for generate_scene
OccluderDraw random_footprint_draw(const RandomFootprintPrior& prior);

// the polygon a draw partitioned (for tests: the union its pieces must make), CCW
std::vector<Vec2> random_footprint_outline(const RandomFootprintPrior& prior, Rng& rng,
                                           bool* convex = nullptr);

}  // namespace laxray
