// The paper's policies' memory and the steps that read and update it (search_memory.hpp).
#include "laxray/policies/search_memory.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/error.hpp"
#include "laxray/perception/distribution.hpp"

namespace laxray {

namespace {

const std::vector<double>& state_values(const PolicyState& state, const std::string& key,
                                        const std::string& source) {
  auto it = state.find(key);
  if (it == state.end()) throw Error(source + ": missing key \"" + key + "\"");
  return it->second;
}

bool integral_in(double v, double lo, double hi) {
  return std::isfinite(v) && v == std::floor(v) && v >= lo && v <= hi;
}

void save_attempt(const PushAttempt& a, std::vector<double>& out) {
  out.insert(out.end(), {static_cast<double>(a.label), static_cast<double>(a.side),
                         static_cast<double>(a.u_min), static_cast<double>(a.u_max)});
}

// pushes of 4 numbers each: label in [1, 255], side -1 or 1, mask columns
std::vector<PushAttempt> restore_attempts(const std::vector<double>& v, const std::string& path) {
  if (v.size() % 4 != 0)
    throw Error(path + " must hold 4 numbers per push (label, side, u_min, u_max)");
  std::vector<PushAttempt> out;
  for (size_t i = 0; i < v.size(); i += 4) {
    const std::string at = path + "[" + std::to_string(i / 4) + "]";
    if (!integral_in(v[i], 1, 255)) throw Error(at + ".label must be an integer in [1, 255]");
    if (v[i + 1] != -1 && v[i + 1] != 1) throw Error(at + ".side must be -1 or 1");
    if (!integral_in(v[i + 2], -1, 1 << 20) || !integral_in(v[i + 3], -1, 1 << 20))
      throw Error(at + ": u_min and u_max must be column indices");
    out.push_back({static_cast<uint8_t>(v[i]), static_cast<int>(v[i + 1]),
                   static_cast<int>(v[i + 2]), static_cast<int>(v[i + 3])});
  }
  return out;
}

}  // namespace

int state_integer(const PolicyState& state, const std::string& key, int lo, int hi,
                  const std::string& source) {
  const std::vector<double>& v = state_values(state, key, source);
  if (v.size() != 1 || !integral_in(v[0], lo, hi))
    throw Error(source + "." + key + " must be one integer in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
  return static_cast<int>(v[0]);
}

const std::vector<std::string>& SearchMemory::keys() {
  static const std::vector<std::string> k = {"history", "futile", "last", "pose_count", "poses"};
  return k;
}

void SearchMemory::save(PolicyState& state) const {
  state["history"] = history;
  std::vector<double>& f = state["futile"];
  f.clear();
  for (const PushAttempt& a : futile) save_attempt(a, f);
  std::vector<double>& l = state["last"];
  l.clear();
  if (has_last) save_attempt(last, l);
  state["pose_count"] = {static_cast<double>(poses.size())};
  std::vector<double>& p = state["poses"];
  p.clear();
  for (size_t i = 0; i < poses.size(); ++i)
    if (poses[i]) p.push_back(static_cast<double>(i));
}

void SearchMemory::restore(const PolicyState& state, const std::string& source) {
  SearchMemory m;
  const std::vector<double>& h = state_values(state, "history", source);
  for (size_t i = 0; i < h.size(); ++i)
    if (!std::isfinite(h[i]) || h[i] < 0)
      throw Error(source + ".history[" + std::to_string(i) + "] must be finite and >= 0");
  m.history = h;
  m.futile = restore_attempts(state_values(state, "futile", source), source + ".futile");
  const std::vector<PushAttempt> last =
      restore_attempts(state_values(state, "last", source), source + ".last");
  if (last.size() > 1) throw Error(source + ".last must hold at most one push");
  m.has_last = !last.empty();
  if (m.has_last) m.last = last[0];
  const int n = state_integer(state, "pose_count", 0, 1 << 24, source);
  m.poses.assign(static_cast<size_t>(n), 0);
  const std::vector<double>& p = state_values(state, "poses", source);
  for (size_t i = 0; i < p.size(); ++i) {
    if (!integral_in(p[i], 0, n - 1))
      throw Error(source + ".poses[" + std::to_string(i) +
                  "] must be an integer in [0, pose_count)");
    m.poses[static_cast<size_t>(p[i])] = 1;
  }
  *this = std::move(m);
}

void record_history(Decision& d, SearchMemory& memory, bool use_history,
                    const HistoryOptions& history) {
  d.history_before = memory.history;
  // pose counts: the minimum is over P_t n_t, which memory keeps; the policy gets it on P_t's
  // scale (divided by n_t)
  const bool counts = use_history && history.values == HistoryOptions::Values::kPoseCounts;
  const int n = d.distribution_poses;
  std::vector<double> present = d.p1d;
  if (counts) {
    double mass = 0;
    for (double v : present) mass += v;
    if (n <= 0 && mass > 0)
      throw Error(
          "history.values = pose_counts needs a perception with target poses (the "
          "exact oracle); this one reports none");
    for (double& v : present) v *= std::max(n, 0);
  }
  const std::vector<double> kept = use_history ? history_update(memory.history, present) : present;
  d.history_after = kept;
  if (counts && n > 0) {
    for (double& v : d.history_before) v /= n;
    for (double& v : d.history_after) v /= n;
  }
  if (use_history && history.renormalise) {
    double mass = 0;
    for (double v : d.history_after) mass += v;
    if (mass > 0)
      for (double& v : d.history_after) v /= mass;
  }
  d.entropy = entropy(d.history_after);
  memory.history = counts ? kept : d.history_after;
}

CandidateSet policy_candidates(const Observation& obs, SearchMemory& memory,
                               const CandidateOptions& options, void (*refine)(SceneEstimate&)) {
  CandidateSet set;
  set.estimate = estimate_objects(obs);
  if (refine) refine(set.estimate);
  auto columns_now = [&](uint8_t label, int& u0, int& u1) {
    const ObjectEstimate* o = set.estimate.find(label);
    u0 = o ? o->u_min : -1;
    u1 = o ? o->u_max : -1;
  };
  // a futile entry lapses once its object's mask has moved (pushed along by another push)
  std::vector<PushAttempt> kept;
  for (const PushAttempt& f : memory.futile) {
    int u0, u1;
    columns_now(f.label, u0, u1);
    if (u0 == f.u_min && u1 == f.u_max) kept.push_back(f);
  }
  memory.futile = kept;
  if (memory.has_last) {
    // the last push was futile when its object's mask still spans the same columns
    int u0, u1;
    columns_now(memory.last.label, u0, u1);
    if (u0 == memory.last.u_min && u1 == memory.last.u_max) memory.futile.push_back(memory.last);
    memory.has_last = false;
  }
  for (const PushAction& a : candidate_pushes(obs, set.estimate, options)) {
    bool futile = false;
    if (options.futile_memory)
      for (const PushAttempt& f : memory.futile) futile |= f.label == a.label && f.side == a.side;
    if (!futile) set.pushes.push_back(a);
  }
  return set;
}

namespace {

// columns of a mask shifted by s that fall on the seen target's columns
int target_overlap(const ObjectEstimate& o, const ObjectEstimate& target, int shift) {
  int n = 0;
  const int W = static_cast<int>(o.columns.size());
  for (int u = o.u_min; u <= o.u_max; ++u) {
    const int m = u + shift;
    if (o.columns[static_cast<size_t>(u)] && m >= 0 && m < W &&
        target.columns[static_cast<size_t>(m)])
      ++n;
  }
  return n;
}

}  // namespace

bool covers_seen_target_more(const SceneEstimate& est, const ObjectEstimate& o,
                             const PushAction& a) {
  return est.target_seen && o.z_front < est.target.z_front &&
         target_overlap(o, est.target, a.pixel_shift) > target_overlap(o, est.target, 0);
}

void remember_push(SearchMemory& memory, const Decision& d, const SceneEstimate& estimate) {
  if (!d.has_action) return;
  const ObjectEstimate* o = estimate.find(d.action.label);
  memory.has_last = o != nullptr;
  if (o) memory.last = {d.action.label, d.action.side, o->u_min, o->u_max};
}

std::vector<int> possible_poses(const std::vector<uint8_t>& consistent, SearchMemory& memory) {
  std::vector<uint8_t> flags = consistent;
  if (memory.poses.size() == flags.size()) {
    bool any = false;
    for (size_t i = 0; i < flags.size(); ++i) any |= flags[i] && memory.poses[i];
    if (any)
      for (size_t i = 0; i < flags.size(); ++i) flags[i] = flags[i] && memory.poses[i];
  }
  memory.poses = flags;
  std::vector<int> poses;
  for (size_t i = 0; i < flags.size(); ++i)
    if (flags[i]) poses.push_back(static_cast<int>(i));
  return poses;
}

Decision perceive(Perception& perception, const Observation& obs, SearchMemory& memory,
                  bool use_history, Occupancy* occupancy, const HistoryOptions& history) {
  Decision d;
  Occupancy occ = perception.predict(obs);
  d.p1d = occ.p1d;
  d.consistent_poses = occ.consistent_poses;
  for (uint8_t f : occ.consistent) d.distribution_poses += f ? 1 : 0;
  record_history(d, memory, use_history, history);
  if (occupancy) *occupancy = std::move(occ);
  return d;
}

double area_reduction(const ObjectEstimate& o, const PushAction& a, const std::vector<double>& p) {
  const int W = static_cast<int>(p.size());
  double before = 0, after = 0;
  for (int u = o.u_min; u <= o.u_max; ++u) {
    if (!o.columns[static_cast<size_t>(u)]) continue;
    before += p[static_cast<size_t>(u)];
    const int moved = u + a.pixel_shift;
    if (moved >= 0 && moved < W) after += p[static_cast<size_t>(moved)];
  }
  return before - after;
}

}  // namespace laxray
