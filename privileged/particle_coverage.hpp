#pragma once
// How much of the true layout's unseen parts belief's samples hold (the diagnostic of
// `belief.particles`, bench/perf/bench_policies.cpp's BM_BeliefParticleCoverage). Privileged: it
// reads the true layout (TrueBelief's sample), so it is a measurement, never a policy's input.
#include <vector>

#include "laxray/policies/belief.hpp"

namespace laxray {

// Counts over decisions: of each kind of unseen part, how often it lies inside the samples'
// spread (`covered`) out of how many there were (`cases`).
struct ParticleCoverage {
  // the target's centre inside the box of the samples' target centres (grown by the tolerance)
  long target = 0, target_cases = 0;
  // a seen object's back (its footprint's largest z) inside the samples' range of that object's
  // back (grown by the tolerance); an object no sample holds is not covered
  long backs = 0, back_cases = 0;
  // a wholly unseen object (not the target) overlapped by an unlabelled object of some sample
  long hidden = 0, hidden_cases = 0;
};

// Add one decision: `truth` is the true layout (TrueBelief::samples: labels for the objects the
// observation shows, kNoObject for the others and the target), `samples` what belief planned on;
// `tolerance`: m, the oracle's depth tolerance.
void add_particle_coverage(const BeliefSample& truth, const std::vector<BeliefSample>& samples,
                           double tolerance, ParticleCoverage& out);

}  // namespace laxray
