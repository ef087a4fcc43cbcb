#pragma once
// The toolkit a policy is built from, built-in or outside (examples/cpp_policy): the memory the
// paper's policies carry through one search (P'_{t-1}, the futile pushes, the possible poses) and
// the steps that read and update it. A policy owns one SearchMemory and clears it in reset()
// (policy.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/perception/objects.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/history.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

// a push, with its object's mask columns when it was chosen
struct PushAttempt {
  uint8_t label = 0;
  int side = 0;
  int u_min = 0, u_max = 0;
};

struct SearchMemory {
  std::vector<double> history;  // P'_{t-1} (empty before the first step)
  // Futile pushes: a push after which the pushed object's mask did not move (an unseen object
  // or the hidden target blocked it) is not repeated while that object's mask stays where it
  // was (candidates.futile_memory; our addition: without it a policy may repeat a blocked push
  // until its budget runs out).
  std::vector<PushAttempt> futile;
  bool has_last = false;
  PushAttempt last;  // the last push, with its object's mask columns before it
  // 1 for each grid pose consistent with every real observation so far (empty before the first
  // step; Unveil and belief)
  std::vector<uint8_t> poses;

  // as the state's keys "history", "futile" (4 numbers per push), "last" (0 or 4), "pose_count"
  // (1) and "poses" (the flagged indices)
  void save(PolicyState& state) const;
  // strict: every key required and checked (errors name `source` and the key); other keys of
  // `state` are the caller's
  void restore(const PolicyState& state, const std::string& source);
  static const std::vector<std::string>& keys();
};

// a decision's distributions from the perception: P_t, P'_{t-1}, P'_t and c_t (memory updated)
// (and the perception's whole result in `occupancy`, when given)
Decision perceive(Perception& perception, const Observation& obs, SearchMemory& memory,
                  bool use_history, Occupancy* occupancy = nullptr,
                  const HistoryOptions& history = {});

// fill d.history_before / history_after / entropy from d.p1d and the memory, and update the
// memory; without history (M-DAR) P'_t = P_t
void record_history(Decision& d, SearchMemory& memory, bool use_history,
                    const HistoryOptions& history = {});

// the observation's objects and the candidate pushes a policy may choose from, after updating
// the memory's futile pushes (was the last push futile?) and dropping them
struct CandidateSet {
  SceneEstimate estimate;
  std::vector<PushAction> pushes;
};
// `refine`, when given, adjusts the object estimates the candidates are computed from (Unveil's
// depth clipping, unveil.hpp); the set's estimate is the adjusted one
CandidateSet policy_candidates(const Observation& obs, SearchMemory& memory,
                               const CandidateOptions& options,
                               void (*refine)(SceneEstimate&) = nullptr);
// DAR's rule (paper §IV-B): would this push move an object in front of a partly seen target
// over more of the target's columns? (only objects in front of it can cover it)
bool covers_seen_target_more(const SceneEstimate& est, const ObjectEstimate& object,
                             const PushAction& push);
// remember the chosen push so the next decision can tell whether it moved anything
void remember_push(SearchMemory& memory, const Decision& d, const SceneEstimate& estimate);

// the grid poses consistent with this and every earlier real observation (the target never
// moves, so a pose ruled out once stays ruled out; restarting from this one when none is), as
// ascending indices; remembered in memory.poses for the next decision (Unveil, Belief)
std::vector<int> possible_poses(const std::vector<uint8_t>& consistent, SearchMemory& memory);

// DAR's score of one push on a 1D distribution: sum_x I_o(x) P(x) before minus after the mask
// moves by the action's pixel shift (positive = the push uncovers mass)
double area_reduction(const ObjectEstimate& object, const PushAction& action,
                      const std::vector<double>& p);

// one integer of a saved state: the single value of `key`, integral and in [lo, hi] (errors name
// `source`.`key`)
int state_integer(const PolicyState& state, const std::string& key, int lo, int hi,
                  const std::string& source);

}  // namespace laxray
