#include "laxray/engine/push.hpp"

#include <cmath>

#include "laxray/base/error.hpp"
#include "laxray/base/push_chain.hpp"

namespace laxray {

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
  world_footprints(m, s, world);
  const ChainPolygons polygons{&world, m.footprint_offset.data(), m.footprint_count.data(), n};
  const ChainPush chain = push_chain(polygons, shelf_interior(m.shelf), m.target,
                                     m.target_contact == SceneModel::TargetContact::kStops, object,
                                     dir, distance, s.x.data(), s.z.data());
  PushResult result;
  result.moved = chain.moved;
  result.carried = chain.carried;
  result.stop = chain.stop == ChainPush::Stop::kWall     ? PushResult::Stop::kWall
                : chain.stop == ChainPush::Stop::kTarget ? PushResult::Stop::kTarget
                                                         : PushResult::Stop::kCompleted;
  return result;
}

}  // namespace laxray
