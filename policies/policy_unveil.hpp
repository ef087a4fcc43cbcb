#pragma once
// Unveil (ours, unveil.hpp): its options and their table (policy_unveil.cpp: the table and the
// class; unveil.hpp: the pose-value search it runs).
#include <memory>
#include <string>

#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"

namespace laxray {

struct UnveilOptions {
  int horizon = 1;                  // pushes looked ahead, [1, 4]
  double visible = kDefaultReveal;  // seen share of a pose's silhouette that counts as revealed
  double object_weight = 0.5;       // value factor per object in the way, (0, 1)
  double discount = 0.95;           // per step of the sequence, (0, 1]
  double depth_tolerance = 0.005;   // m; the oracle's: a pixel shows the target at a pose when
                                    // its depth is beyond the pose's depth + tolerance
  // clip each object's estimated back at the front of a seen object behind it (clip_depths)
  bool clip_depths = true;
  // pixels covered by an object with no candidate push count as never uncovered (movable_only)
  bool movable_only = true;
  // the sweep rule (policy_unveil.cpp): push objects towards one side while that helps
  bool sweep = true;
  // a push's gain from the pose values above; false: DAR's area reduction on P'_t instead
  bool pose_gain = true;
};

// its keys (a scenario's "unveil" object, laxray.Policy("unveil", **options), docs/options.md)
const OptionTable<UnveilOptions>& unveil_option_table();
// throws laxray::Error naming `source` and the field when an option is out of range
void validate_unveil_options(const UnveilOptions& options, const std::string& source);

class Perception;
class Policy;
struct PolicyOptions;  // policy.hpp, which holds this policy's options as a member

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_unveil_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
