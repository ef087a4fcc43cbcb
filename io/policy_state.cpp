#include "laxray/io/policy_state.hpp"

#include <cmath>

#include "laxray/base/error.hpp"

namespace laxray {

namespace {

Json attempt_to_json(const PolicyMemory::Attempt& a) {
  return Json{{"label", a.label}, {"side", a.side}, {"u_min", a.u_min}, {"u_max", a.u_max}};
}

PolicyMemory::Attempt attempt_from_json(const Json& j, const std::string& path) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  PolicyMemory::Attempt a;
  const int label = get_int(j, "label", path);
  if (label < 1 || label > 255) throw Error(path + ".label must be in [1, 255]");
  a.label = static_cast<uint8_t>(label);
  a.side = get_int(j, "side", path);
  if (a.side != -1 && a.side != 1) throw Error(path + ".side must be -1 or 1");
  a.u_min = get_int(j, "u_min", path);
  a.u_max = get_int(j, "u_max", path);
  return a;
}

}  // namespace

Json policy_memory_to_json(const PolicyMemory& m) {
  Json futile = Json::array();
  for (const PolicyMemory::Attempt& a : m.futile) futile.push_back(attempt_to_json(a));
  Json j{{"history", m.history},
         {"scan_direction", m.scan_direction},
         {"scan_reversed", m.scan_reversed},
         {"futile", futile},
         {"last", m.has_last ? attempt_to_json(m.last) : Json(nullptr)}};
  // Unveil's possible poses (the indices flagged, of pose_count grid poses) and sweep side
  Json poses = Json::array();
  for (size_t i = 0; i < m.poses.size(); ++i)
    if (m.poses[i]) poses.push_back(i);
  j["pose_count"] = m.poses.size();
  j["poses"] = poses;
  j["sweep_direction"] = m.sweep_direction;
  return j;
}

PolicyMemory policy_memory_from_json(const Json& j, const std::string& path) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  PolicyMemory m;
  const Json& h = require_key(j, "history", path);
  if (!h.is_array()) throw Error(path + ".history must be an array of numbers");
  for (size_t i = 0; i < h.size(); ++i) {
    const double v = as_number(h[i], path + ".history[" + std::to_string(i) + "]");
    if (!std::isfinite(v) || v < 0)
      throw Error(path + ".history[" + std::to_string(i) + "] must be finite and >= 0");
    m.history.push_back(v);
  }
  m.scan_direction = get_int(j, "scan_direction", path);
  if (m.scan_direction < -1 || m.scan_direction > 1)
    throw Error(path + ".scan_direction must be -1, 0 or 1");
  const Json& r = require_key(j, "scan_reversed", path);
  if (!r.is_boolean()) throw Error(path + ".scan_reversed must be true or false");
  m.scan_reversed = r.get<bool>();
  const Json& f = require_key(j, "futile", path);
  if (!f.is_array()) throw Error(path + ".futile must be an array");
  for (size_t i = 0; i < f.size(); ++i)
    m.futile.push_back(attempt_from_json(f[i], path + ".futile[" + std::to_string(i) + "]"));
  const Json& last = require_key(j, "last", path);
  if (!last.is_null()) {
    m.last = attempt_from_json(last, path + ".last");
    m.has_last = true;
  }
  // Unveil's keys (optional: state files of other policies written before them lack them)
  if (j.contains("pose_count")) {
    const int n = get_int(j, "pose_count", path);
    if (n < 0 || n > (1 << 24)) throw Error(path + ".pose_count must be in [0, 2^24]");
    m.poses.assign(static_cast<size_t>(n), 0);
    const Json& ps = require_key(j, "poses", path);
    if (!ps.is_array()) throw Error(path + ".poses must be an array of pose indices");
    for (size_t i = 0; i < ps.size(); ++i) {
      const std::string at = path + ".poses[" + std::to_string(i) + "]";
      if (!ps[i].is_number_integer()) throw Error(at + " must be an integer");
      const int64_t k = ps[i].get<int64_t>();
      if (k < 0 || k >= n) throw Error(at + " must be in [0, pose_count)");
      m.poses[static_cast<size_t>(k)] = 1;
    }
  }
  if (j.contains("sweep_direction")) {
    m.sweep_direction = get_int(j, "sweep_direction", path);
    if (m.sweep_direction < -1 || m.sweep_direction > 1)
      throw Error(path + ".sweep_direction must be -1, 0 or 1");
  }
  return m;
}

}  // namespace laxray
