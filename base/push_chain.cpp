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

// Broad phase of a sweep along x (dir = (dir_x, 0)): can polygon a, moving up to `reach`, meet
// b? Not when their z ranges are apart (a lateral sweep never changes z), when b lies behind a,
// or when b lies beyond a's reach; the margin keeps every rejected pair far from the exact
// test's tolerance, so the exact test would reject it too.
bool lateral_may_meet(const Box2& a, const Box2& b, double dir_x, double reach) {
  constexpr double kMargin = 1e-6;
  if (a.max_z < b.min_z - kMargin || b.max_z < a.min_z - kMargin) return false;
  if (dir_x > 0) return b.max_x >= a.min_x - kMargin && b.min_x <= a.max_x + reach + kMargin;
  return b.min_x <= a.max_x + kMargin && b.max_x >= a.min_x - reach - kMargin;
}

}  // namespace

std::vector<int> polygons_above(const ChainPolygons& polys, int i) {
  std::vector<int> out;
  if (!polys.stacked()) return out;
  // breadth first over the support forest: the polygons resting on the last level found
  std::vector<int> frontier{i};
  while (!frontier.empty()) {
    std::vector<int> next;
    for (int f : frontier)
      for (int j = 0; j < polys.n; ++j)
        if (polys.support[j] == f) next.push_back(j);
    out.insert(out.end(), next.begin(), next.end());
    frontier.swap(next);
  }
  return out;
}

ChainPush push_chain(const ChainPolygons& polys, const Box2& inside, int target, bool target_stops,
                     int object, Vec2 dir, double distance, double* x, double* z) {
  const int n = polys.n;
  ChainPush result;
  std::vector<char> moving(static_cast<size_t>(n), 0);
  // a polygon joins the moving group with everything resting on it (flat: alone)
  auto join = [&](int j) {
    moving[static_cast<size_t>(j)] = 1;
    result.carried.push_back(j);
    for (int a : polygons_above(polys, j))
      if (!moving[static_cast<size_t>(a)]) {
        moving[static_cast<size_t>(a)] = 1;
        result.carried.push_back(a);
      }
  };
  join(object);
  std::vector<Vec2>& world = *polys.world;
  auto poly = [&](int i) { return polys.polygon(i); };
  const double kSimultaneous = 1e-12;

  // a lateral push tests only the pairs its broad phase cannot rule out (any other direction:
  // every pair)
  const bool lateral = dir.z == 0;
  std::vector<Box2> box(static_cast<size_t>(lateral ? n : 0));
  for (int i = 0; lateral && i < n; ++i) box[static_cast<size_t>(i)] = polygon_bounds(poly(i));
  auto may_meet = [&](int i, int j, double reach) {
    return polys.levels_overlap(i, j) &&
           (!lateral || lateral_may_meet(box[static_cast<size_t>(i)], box[static_cast<size_t>(j)],
                                         dir.x, reach));
  };

  double remaining = distance;
  while (remaining > 0) {
    // earliest event of the moving group: a wall, the target, or a resting polygon
    double t_wall = kInf;
    for (int i : result.carried)
      t_wall = std::min(t_wall, wall_time_of_impact(poly(i), inside, dir));
    double t_hit = kInf;
    for (int i : result.carried)
      for (int j = 0; j < n; ++j)
        if (!moving[j] && may_meet(i, j, remaining))
          t_hit = std::min(t_hit, sweep_time_of_impact(poly(i), poly(j), dir, remaining));
    // stacks: a polygon sliding on a support that stays put reaches the support's edge
    double t_edge = kInf;
    for (int i = 0; polys.stacked() && i < n; ++i) {
      const int k = polys.support[i];
      if (moving[static_cast<size_t>(i)] && k >= 0 && !moving[static_cast<size_t>(k)])
        t_edge = std::min(t_edge, containment_time_of_impact(poly(i), poly(k), dir, remaining));
    }
    const double t = std::min({t_wall, t_hit, t_edge, remaining});

    // advance the whole group by t
    for (int i : result.carried) {
      x[i] += t * dir.x;
      z[i] += t * dir.z;
      const uint32_t o = polys.offset[i];
      for (uint32_t k = 0; k < polys.count[i]; ++k) world[o + k] = world[o + k] + t * dir;
      if (lateral) box[static_cast<size_t>(i)] = polygon_bounds(poly(i));
    }
    result.moved += t;
    remaining -= t;
    if (t_wall <= t + kSimultaneous) {
      result.stop = ChainPush::Stop::kWall;
      break;
    }
    if (t_edge <= t + kSimultaneous) {
      result.stop = ChainPush::Stop::kSupportEdge;
      break;
    }
    if (remaining <= 0 || t_hit > t + kSimultaneous) break;  // the full distance was travelled
    // contacts at this instant join the group, except that the target may stop the push
    bool hit_target = false;
    std::vector<int> joined;
    for (int i : result.carried)
      for (int j = 0; j < n; ++j)
        if (!moving[j] && may_meet(i, j, remaining) &&
            sweep_time_of_impact(poly(i), poly(j), dir, remaining) <= kSimultaneous) {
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
    for (int j : joined)
      if (!moving[static_cast<size_t>(j)]) join(j);
  }
  return result;
}

std::vector<EdgePush> edge_pushes(const ChainPolygons& polys, const Box2& inside, int target,
                                  double blade, bool blade_margin, bool half_steps,
                                  double min_distance) {
  const int n = polys.n;
  auto poly = [&](int i) { return polys.polygon(i); };
  std::vector<EdgePush> out;
  std::vector<Box2> box(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) box[static_cast<size_t>(i)] = polygon_bounds(poly(i));
  std::vector<int> group;  // the polygon pushed and everything resting on it
  std::vector<char> in_group(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    if (i == target) continue;
    const Box2 b = box[static_cast<size_t>(i)];
    const double q_z = 0.5 * (b.min_z + b.max_z);
    group.assign(1, i);
    for (int a : polygons_above(polys, i)) group.push_back(a);
    for (int g : group) in_group[static_cast<size_t>(g)] = 1;
    for (int side : {-1, +1}) {
      // the blade's slot beside the polygon, from the opening to its mid-depth
      const double x0 = side < 0 ? b.min_x - blade : b.max_x;
      const double x1 = side < 0 ? b.min_x : b.max_x + blade;
      if (x0 < inside.min_x || x1 > inside.max_x) continue;
      const Vec2 slot[4] = {{x0, 0.0}, {x1, 0.0}, {x1, q_z}, {x0, q_z}};
      // the slot is an axis-aligned box: its own axes are among the separating axes, so bounds
      // clearly apart (by more than the overlap tolerance) already rule an overlap out; with
      // stacks the blade spans the polygon's height range, so only polygons at its level block
      bool blocked = false;
      for (int j = 0; j < n && !blocked; ++j) {
        const Box2& q = box[static_cast<size_t>(j)];
        const double gap =
            std::max(std::max(q.min_x - x1, x0 - q.max_x), std::max(q.min_z - q_z, 0.0 - q.max_z));
        blocked = j != i && gap < 1e-7 && polys.levels_overlap(i, j) &&
                  polygons_overlap({slot, 4}, poly(j));
      }
      if (blocked) continue;
      // free run of the moving group to the first contact: a wall or another polygon (the
      // target included) at its level, or the edge of the polygon's support
      const Vec2 dir{side < 0 ? 1.0 : -1.0, 0.0};
      double room = side < 0 ? inside.max_x - b.max_x : b.min_x - inside.min_x;
      for (size_t g = 1; g < group.size(); ++g) {
        const Box2& c = box[static_cast<size_t>(group[g])];
        room = std::min(room, side < 0 ? inside.max_x - c.max_x : c.min_x - inside.min_x);
      }
      for (int m : group)
        for (int j = 0; j < n; ++j)
          if (!in_group[static_cast<size_t>(j)] && polys.levels_overlap(m, j) &&
              lateral_may_meet(box[static_cast<size_t>(m)], box[static_cast<size_t>(j)], dir.x,
                               room))
            room = std::min(room, sweep_time_of_impact(poly(m), poly(j), dir, room));
      if (polys.stacked() && polys.support[i] >= 0)
        room =
            std::min(room, containment_time_of_impact(poly(i), poly(polys.support[i]), dir, room));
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
    for (int g : group) in_group[static_cast<size_t>(g)] = 0;
  }
  return out;
}

namespace {
double grid_base(double min_distance) {
  return min_distance > 0 ? min_distance : 0.01;
}
}  // namespace

// doubling from the base is exact in binary floating point, so every caller gets the same grid
// values bit for bit
double snap_push_distance(double distance, double min_distance) {
  const double m = std::abs(distance);
  double g = grid_base(min_distance);
  if (!(m >= g)) return 0.0;
  while (g * 2 <= m) g *= 2;
  return distance < 0 ? -g : g;
}

std::vector<double> push_distance_grid(double min_distance, double max_distance) {
  std::vector<double> out;
  for (double g = grid_base(min_distance); g <= max_distance; g *= 2) out.push_back(g);
  return out;
}

}  // namespace laxray
