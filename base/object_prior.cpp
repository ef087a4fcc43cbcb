// The object prior's option table (object_prior.hpp).
#include "laxray/base/object_prior.hpp"

#include "laxray/base/geometry.hpp"

namespace laxray {

const OptionTable<ObjectPrior>& object_prior_table() {
  using P = ObjectPrior;
  static const OptionTable<P> table = [] {
    OptionTable<P> t;
    t.real("cylinder_probability", &P::cylinder_probability, closed(0, 1),
           "chance that an occluder is a cylinder (else a cuboid)")
        .real("cuboid_side_min", &P::cuboid_side_min, above(0),
              "m; cuboids' square side U(min, max)")
        .real("cuboid_side_max", &P::cuboid_side_max, above(0), "m")
        .real("cuboid_height", &P::cuboid_height, above(0), "m; every cuboid's height")
        .real("cylinder_radius_min", &P::cylinder_radius_min, above(0),
              "m; cylinders' radius U(min, max)")
        .real("cylinder_radius_max", &P::cylinder_radius_max, above(0), "m")
        .real("cylinder_height_min", &P::cylinder_height_min, above(0),
              "m; cylinders' height U(min, max)")
        .real("cylinder_height_max", &P::cylinder_height_max, above(0), "m")
        .integer("cylinder_sides", &P::cylinder_sides, closed(3, Prism::kMaxSides),
                 "sides of the regular polygon a cylinder is")
        .invariant([](const P& p, const std::string& path) {
          check_ordered(p.cuboid_side_min, p.cuboid_side_max, path, "cuboid_side_min",
                        "cuboid_side_max");
          check_ordered(p.cylinder_radius_min, p.cylinder_radius_max, path, "cylinder_radius_min",
                        "cylinder_radius_max");
          check_ordered(p.cylinder_height_min, p.cylinder_height_max, path, "cylinder_height_min",
                        "cylinder_height_max");
        });
    return t;
  }();
  return table;
}

}  // namespace laxray
