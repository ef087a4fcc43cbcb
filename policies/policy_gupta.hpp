#pragma once
// Gupta-2013's occupancy (paper §VI-B): "an occupancy distribution informed only by the occluding
// object shapes", the analogue of [17]'s information gain "in width considering the gravity
// constraint". Two readings:
//   pixels        P(x) proportional to the seen occluder pixels in column x (our default: the
//                 occluders' image shapes);
//   hidden_depth  P(x) proportional to the depth hidden behind an occluder in column x: the
//                 largest, over the column's occluder pixels, of the empty shelf's depth less the
//                 observed depth (the unexplored floor area behind each seen object, width times
//                 depth, as [17]'s unexplored volume is on a shelf whose objects stand on its
//                 floor).
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"

namespace laxray {

struct GuptaOptions {
  std::string occupancy = "pixels";  // "pixels" | "hidden_depth"
};

// its keys (a scenario's "gupta" object, laxray.Policy("gupta", **options), docs/options.md)
const OptionTable<GuptaOptions>& gupta_option_table();

class Perception;
class Policy;
struct PolicyOptions;  // policy.hpp, which holds this policy's options as a member

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_gupta_policy(Perception& perception, PolicyOptions options);

// Gupta-2013's P(x) of one observation under `options` (sums to 1; all 0 without occluders).
// `empty_depth` is empty_shelf_depth(obs.camera, obs.shelf) (hidden_depth only).
std::vector<double> gupta_occupancy(const Observation& obs, const GuptaOptions& options,
                                    const std::vector<float>& empty_depth);

}  // namespace laxray
