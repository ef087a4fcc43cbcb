#include "laxray/engine/push.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/error.hpp"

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

PushResult push_object(const SceneModel& m, SceneState& s, int object, Vec2 dir, double distance) {
  const int n = static_cast<int>(m.object_count());
  if (object < 0 || object >= n)
    throw Error("push: object id " + std::to_string(object) + " is not in the scene (0.." +
                std::to_string(n - 1) + ")");
  if (object == m.target)
    throw Error("push: the target is never pushed itself; choose another object");
  if (!std::isfinite(distance) || distance < 0)
    throw Error("push: distance must be finite and non-negative");
  const double len = std::sqrt(dir.x * dir.x + dir.z * dir.z);
  if (!(len > 1e-12) || !std::isfinite(len))
    throw Error("push: direction must be a non-zero 2D vector");
  dir = (1.0 / len) * dir;

  PushResult result;
  result.carried.push_back(object);
  std::vector<char> moving(static_cast<size_t>(n), 0);
  moving[static_cast<size_t>(object)] = 1;
  std::vector<Vec2> world;
  world_footprints(m, s, world);
  const Box2 inside = shelf_interior(m.shelf);
  auto poly = [&](int i) {
    return PolygonView{world.data() + m.footprint_offset[i], m.footprint_count[i]};
  };
  const double kSimultaneous = 1e-12;

  double remaining = distance;
  while (remaining > 0) {
    // earliest event of the moving group: a wall, the target, or a resting object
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
      s.x[i] += t * dir.x;
      s.z[i] += t * dir.z;
      const uint32_t o = m.footprint_offset[i];
      for (uint32_t k = 0; k < m.footprint_count[i]; ++k) world[o + k] = world[o + k] + t * dir;
    }
    result.moved += t;
    remaining -= t;
    if (t_wall <= t + kSimultaneous) {
      result.stop = PushResult::Stop::kWall;
      break;
    }
    if (remaining <= 0 || t_hit > t + kSimultaneous) break;  // the full distance was travelled
    // contacts at this instant: they join the group, except that the target stops the push
    // under TargetContact::kStops
    const bool target_stops = m.target_contact == SceneModel::TargetContact::kStops;
    bool hit_target = false;
    std::vector<int> joined;
    for (int i : result.carried)
      for (int j = 0; j < n; ++j)
        if (!moving[j] && sweep_time_of_impact(poly(i), poly(j), dir, remaining) <= kSimultaneous) {
          if (j == m.target && target_stops)
            hit_target = true;
          else if (std::find(joined.begin(), joined.end(), j) == joined.end())
            joined.push_back(j);
        }
    if (hit_target) {
      result.stop = PushResult::Stop::kTarget;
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

}  // namespace laxray
