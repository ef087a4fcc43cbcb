#pragma once
// The optimum (privileged/optimal.hpp) as a rollout: the same loop, trace, hash, frames and
// statistics as every policy's (bench/rollout.hpp).
#include "laxray/bench/rollout.hpp"
#include "laxray/privileged/optimal.hpp"

namespace laxray {

// The optimum run through the same rollout loop as every policy (so its trace, hash, frames and
// statistics are like theirs): it plans at its first decision (timed there) and replays the
// plan. Sensor noise is ignored (it sees the truth). Termination: "revealed" when solved,
// "bound" (a success) when the beam found the plan, else "unsolvable" or "limit". `plan` (optional)
// receives the search result.
RolloutResult run_optimal_rollout(const Scene& scene, const RolloutConfig& config,
                                  const OptimalOptions& options, OptimalResult* plan = nullptr);

}  // namespace laxray
