#include "laxray/base/push_chain.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

namespace {

// distance a polygon can travel along dir before touching the interior's walls
double wall_time_of_impact(PolygonView p, const Box2& inside, Vec2 dir) {
  const Box2 b = polygon_bounds(p);
  double t = kInf;
  if (dir.x > 1e-15) t = std::min(t, (inside.max_x - b.max_x) / dir.x);
  if (dir.x < -1e-15) t = std::min(t, (inside.min_x - b.min_x) / dir.x);
  if (dir.z > 1e-15) t = std::min(t, (inside.max_z - b.max_z) / dir.z);
  if (dir.z < -1e-15) t = std::min(t, (inside.min_z - b.min_z) / dir.z);
  return std::max(0.0, t);
}

}  // namespace

ChainPush push_chain(const ChainPolygons& polys, const Box2& inside, int target,
                     bool target_stops, int object, Vec2 dir, double distance, double* x,
                     double* z) {
  const int n = polys.n;
  ChainPush result;
  result.carried.push_back(object);
  std::vector<char> moving(static_cast<size_t>(n), 0);
  moving[static_cast<size_t>(object)] = 1;
  std::vector<Vec2>& world = *polys.world;
  auto poly = [&](int i) { return polys.polygon(i); };
  const double kSimultaneous = 1e-12;

  double remaining = distance;
  while (remaining > 0) {
    // earliest event of the moving group: a wall, the target, or a resting polygon
    double t_wall = kInf;
    for (int i : result.carried)
      t_wall = std::min(t_wall, wall_time_of_impact(poly(i), inside, dir));
    double t_hit = kInf;
    for (int i : result.carried)
      for (int j = 0; j < n; ++j)
        if (!moving[j])
          t_hit = std::min(t_hit, sweep_time_of_impact(poly(i), poly(j), dir, remaining));
    const double t = std::min({t_wall, t_hit, remaining});

    // advance the whole group by t
    for (int i : result.carried) {
      x[i] += t * dir.x;
      z[i] += t * dir.z;
      const uint32_t o = polys.offset[i];
      for (uint32_t k = 0; k < polys.count[i]; ++k) world[o + k] = world[o + k] + t * dir;
    }
    result.moved += t;
    remaining -= t;
    if (t_wall <= t + kSimultaneous) {
      result.stop = ChainPush::Stop::kWall;
      break;
    }
    if (remaining <= 0 || t_hit > t + kSimultaneous) break;  // the full distance was travelled
    // contacts at this instant join the group, except that the target may stop the push
    bool hit_target = false;
    std::vector<int> joined;
    for (int i : result.carried)
      for (int j = 0; j < n; ++j)
        if (!moving[j] && sweep_time_of_impact(poly(i), poly(j), dir, remaining) <= kSimultaneous) {
          if (j == target && target_stops)
            hit_target = true;
          else if (std::find(joined.begin(), joined.end(), j) == joined.end())
            joined.push_back(j);
        }
    if (hit_target) {
      result.stop = ChainPush::Stop::kTarget;
      break;
    }
    if (joined.empty()) break;  // numerical corner: no contact found after all
    std::sort(joined.begin(), joined.end());
    for (int j : joined) {
      moving[j] = 1;
      result.carried.push_back(j);
    }
  }
  return result;
}

std::vector<EdgePush> edge_pushes(const ChainPolygons& polys, const Box2& inside, int target,
                                  double blade, bool blade_margin, bool half_steps,
                                  double min_distance) {
  const int n = polys.n;
  auto poly = [&](int i) { return polys.polygon(i); };
  std::vector<EdgePush> out;
  for (int i = 0; i < n; ++i) {
    if (i == target) continue;
    const Box2 b = polygon_bounds(poly(i));
    const double q_z = 0.5 * (b.min_z + b.max_z);
    for (int side : {-1, +1}) {
      // the blade's slot beside the polygon, from the opening to its mid-depth
      const double x0 = side < 0 ? b.min_x - blade : b.max_x;
      const double x1 = side < 0 ? b.min_x : b.max_x + blade;
      if (x0 < inside.min_x || x1 > inside.max_x) continue;
      const Vec2 slot[4] = {{x0, 0.0}, {x1, 0.0}, {x1, q_z}, {x0, q_z}};
      bool blocked = false;
      for (int j = 0; j < n && !blocked; ++j)
        blocked = j != i && polygons_overlap({slot, 4}, poly(j));
      if (blocked) continue;
      // free run to the first contact: a wall or another polygon (the target included)
      const Vec2 dir{side < 0 ? 1.0 : -1.0, 0.0};
      double room = side < 0 ? inside.max_x - b.max_x : b.min_x - inside.min_x;
      for (int j = 0; j < n; ++j)
        if (j != i) room = std::min(room, sweep_time_of_impact(poly(i), poly(j), dir, room));
      if (blade_margin) room -= blade;
      const double steps[2] = {room, 0.5 * room};
      for (int k = 0; k < (half_steps ? 2 : 1); ++k) {
        if (!(steps[k] >= min_distance)) continue;
        EdgePush p;
        p.object = i;
        p.side = side;
        p.slot_x0 = x0;
        p.slot_x1 = x1;
        p.q_z = q_z;
        p.distance = dir.x * steps[k];
        p.half = k == 1;
        out.push_back(p);
      }
    }
  }
  return out;
}

}  // namespace laxray
