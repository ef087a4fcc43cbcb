#include "laxray/policies/policy.hpp"

#include <cctype>

#include "laxray/base/error.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

void record_history(Decision& d, PolicyMemory& memory, bool use_history) {
  d.history_before = memory.history;
  d.history_after = use_history ? history_update(memory.history, d.p1d) : d.p1d;
  d.entropy = entropy(d.history_after);
  memory.history = d.history_after;
}

CandidateSet policy_candidates(const Observation& obs, PolicyMemory& memory,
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
  std::vector<PolicyMemory::Attempt> kept;
  for (const PolicyMemory::Attempt& f : memory.futile) {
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
      for (const PolicyMemory::Attempt& f : memory.futile)
        futile |= f.label == a.label && f.side == a.side;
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

void remember_push(PolicyMemory& memory, const Decision& d, const SceneEstimate& estimate) {
  if (!d.has_action) return;
  const ObjectEstimate* o = estimate.find(d.action.label);
  memory.has_last = o != nullptr;
  if (o) memory.last = {d.action.label, d.action.side, o->u_min, o->u_max};
}

std::vector<int> possible_poses(const std::vector<uint8_t>& consistent, PolicyMemory& memory) {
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

Decision perceive(Perception& perception, const Observation& obs, PolicyMemory& memory,
                  bool use_history, Occupancy* occupancy) {
  Decision d;
  Occupancy occ = perception.predict(obs);
  d.p1d = occ.p1d;
  d.consistent_poses = occ.consistent_poses;
  record_history(d, memory, use_history);
  if (occupancy) *occupancy = std::move(occ);
  return d;
}

std::vector<double> occluder_occupancy(const Observation& obs) {
  const int W = obs.width();
  std::vector<double> p(static_cast<size_t>(W), 0.0);
  double total = 0;
  for (size_t i = 0; i < obs.pixels(); ++i)
    if (obs.labels[i] != kNoObject) {
      p[i % static_cast<size_t>(W)] += 1;
      total += 1;
    }
  if (total > 0)
    for (double& v : p) v /= total;
  return p;
}

namespace {

// "der" + digits -> horizon, or 0 when the name is not of that form
int der_horizon(const std::string& name) {
  if (name.size() <= 3 || name.compare(0, 3, "der") != 0) return 0;
  for (size_t i = 3; i < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return 0;
  if (name.size() > 6) return 0;
  return std::stoi(name.substr(3));
}

}  // namespace

std::string canonical_policy_name(const std::string& name, int horizon) {
  if (name == "der") return "der" + std::to_string(horizon);
  return name;
}

std::unique_ptr<Policy> make_policy(const std::string& name, Perception& perception,
                                    PolicyOptions options) {
  if (name == "scan") return make_scan_policy(perception, options);
  if (name == "unveil") return make_unveil_policy(perception, options);
  if (name == "belief") return make_belief_policy(perception, options);
  if (name == "dar" || name == "mdar" || name == "gupta")
    return make_area_reduction_policy(name, perception, options);
  if (name == "der" || der_horizon(name) > 0) {
    if (name != "der") options.horizon = der_horizon(name);
    if (options.horizon < 1 || options.horizon > 10)
      throw Error("policy " + name + ": the DER horizon must be in [1, 10]");
    return make_der_policy(perception, options);
  }
  // an outside project's policy (register_policy)
  if (std::unique_ptr<Policy> p = make_registered_policy(name, perception, options)) return p;
  std::string others;
  for (const std::string& r : registered_policies()) others += ", " + r;
  throw Error("unknown policy \"" + name +
              "\" (scan, gupta, mdar, dar, der, der1, der2, der3, ..., unveil, belief" + others +
              ")");
}

}  // namespace laxray
