#pragma once
// Pieces shared by the policy implementations (not part of the public policy API).
#include <memory>
#include <string>
#include <vector>

#include "laxray/perception/objects.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

// a decision's distributions from the perception: P_t, P'_{t-1}, P'_t and c_t (memory updated)
// (and the perception's whole result in `occupancy`, when given)
Decision perceive(Perception& perception, const Observation& obs, PolicyMemory& memory,
                  bool use_history, Occupancy* occupancy = nullptr);

// fill d.history_before / history_after / entropy from d.p1d and the memory, and update the
// memory; without history (M-DAR) P'_t = P_t
void record_history(Decision& d, PolicyMemory& memory, bool use_history);

// the observation's objects and the candidate pushes a policy may choose from, after updating
// the memory's futile pushes (was the last push futile?) and dropping them
struct CandidateSet {
  SceneEstimate estimate;
  std::vector<PushAction> pushes;
};
// `refine`, when given, adjusts the object estimates the candidates are computed from (Unveil's
// depth clipping, unveil.hpp); the set's estimate is the adjusted one
CandidateSet policy_candidates(const Observation& obs, PolicyMemory& memory,
                               const CandidateOptions& options,
                               void (*refine)(SceneEstimate&) = nullptr);
// DAR's rule (paper §IV-B): would this push move an object in front of a partly seen target
// over more of the target's columns? (only objects in front of it can cover it)
bool covers_seen_target_more(const SceneEstimate& est, const ObjectEstimate& object,
                             const PushAction& push);
// remember the chosen push so the next decision can tell whether it moved anything
void remember_push(PolicyMemory& memory, const Decision& d, const SceneEstimate& estimate);

// the grid poses consistent with this and every earlier real observation (the target never
// moves, so a pose ruled out once stays ruled out; restarting from this one when none is), as
// ascending indices; remembered in memory.poses for the next decision (Unveil, Belief)
std::vector<int> possible_poses(const std::vector<uint8_t>& consistent, PolicyMemory& memory);

// Gupta-2013's occupancy: no target-shape prior, the target may be behind any seen occluder
// pixel: P(x) proportional to the occluder pixels in column x
std::vector<double> occluder_occupancy(const Observation& obs);

std::unique_ptr<Policy> make_area_reduction_policy(const std::string& which, Perception& perception,
                                                   PolicyOptions options);
std::unique_ptr<Policy> make_scan_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_unveil_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_belief_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
