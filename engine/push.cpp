#include "laxray/engine/push.hpp"

#include <cmath>

#include "laxray/base/error.hpp"
#include "laxray/base/push_chain.hpp"

namespace laxray {

ChainPolygons chain_polygons(const SceneModel& m, const SceneState& s, std::vector<Vec2>& world,
                             std::vector<double>& base) {
  world_footprints(m, s, world);
  ChainPolygons polygons{&world, m.footprint_offset.data(), m.footprint_count.data(),
                         static_cast<int>(m.object_count())};
  // a stacked state brings each object's level and support; a flat one runs the flat physics
  if (is_stacked(s)) {
    base_heights(m, s, base);
    polygons.base = base.data();
    polygons.height = m.height.data();
    polygons.support = s.support.data();
  }
  return polygons;
}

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

  // the physics runs on the world footprints (base/push_chain.hpp), advancing x and z with them
  std::vector<Vec2> world;
  std::vector<double> base;
  const ChainPolygons polygons = chain_polygons(m, s, world, base);
  const ChainPush chain = push_chain(polygons, shelf_interior(m.shelf), m.target,
                                     m.target_contact == SceneModel::TargetContact::kStops, object,
                                     dir, distance, s.x.data(), s.z.data());
  PushResult result;
  result.moved = chain.moved;
  result.carried = chain.carried;
  switch (chain.stop) {
    case ChainPush::Stop::kCompleted:
      result.stop = PushResult::Stop::kCompleted;
      break;
    case ChainPush::Stop::kWall:
      result.stop = PushResult::Stop::kWall;
      break;
    case ChainPush::Stop::kTarget:
      result.stop = PushResult::Stop::kTarget;
      break;
    case ChainPush::Stop::kSupportEdge:
      result.stop = PushResult::Stop::kSupportEdge;
      break;
  }
  return result;
}

const char* push_stop_name(PushResult::Stop stop) {
  switch (stop) {
    case PushResult::Stop::kCompleted:
      return "completed";
    case PushResult::Stop::kWall:
      return "wall";
    case PushResult::Stop::kTarget:
      return "target";
    case PushResult::Stop::kSupportEdge:
      return "support_edge";
  }
  return "?";
}

}  // namespace laxray
