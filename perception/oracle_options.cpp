// The oracle's option tables: its pose grid and its depth tolerance (base/options.hpp).
#include "laxray/perception/consistency.hpp"
#include "laxray/perception/pose_grid.hpp"

namespace laxray {

const OptionTable<PoseGrid>& pose_grid_table() {
  static const OptionTable<PoseGrid> table = [] {
    OptionTable<PoseGrid> t;
    t.integer("nx", &PoseGrid::nx, closed(1, 200), "target positions across the shelf")
        .integer("nz", &PoseGrid::nz, closed(1, 200), "target positions in depth")
        .integer("nrot", &PoseGrid::nrot, closed(1, 64), "target yaws");
    return t;
  }();
  return table;
}

const OptionTable<OccupancyOptions>& occupancy_option_table() {
  static const OptionTable<OccupancyOptions> table = [] {
    OptionTable<OccupancyOptions> t;
    t.real("depth_tolerance", &OccupancyOptions::depth_tolerance, at_least(0),
           "m; a pixel is consistent within this of the pose's depth");
    return t;
  }();
  return table;
}

}  // namespace laxray
