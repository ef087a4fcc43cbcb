#pragma once
// The occluders' families (paper §V), one type for both their users: the generator draws a
// scene's occluders from it (engine/generator.hpp) and belief draws its hidden occluders from
// the same prior (policies/belief.hpp; the bench hands belief the generator's).
#include "laxray/base/options.hpp"

namespace laxray {

struct ObjectPrior {
  double cylinder_probability = 0.5;  // else a cuboid
  // cuboids: square base of side U(min, max), fixed height (m)
  double cuboid_side_min = 0.02, cuboid_side_max = 0.10, cuboid_height = 0.10;
  // cylinders: regular n-gons, radius U(min, max), height U(min, max) (m)
  double cylinder_radius_min = 0.02, cylinder_radius_max = 0.05;
  double cylinder_height_min = 0.10, cylinder_height_max = 0.20;
  int cylinder_sides = 16;
};

// its rows (flat keys of a scenario's "generator" object) and min <= max invariants
const OptionTable<ObjectPrior>& object_prior_table();

}  // namespace laxray
