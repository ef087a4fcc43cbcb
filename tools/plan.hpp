#pragma once
// `laxray plan`: one decision from a real RGB-D frame, for a robot loop that calls it once per
// step. The images become an Observation (base/observation.hpp) exactly as a simulated one
// would, and the decision is made by the same policy code as a rollout's (make_policy); the
// policy's memory is kept between calls in a state file (io/policy_state.hpp).
//
// Set-up file ("laxray.setup/1"): camera (as in scene files), shelf, target {width, depth,
// height}, optional blade {thickness 0.01, height 0.02}, min_push_distance (0.01), reveal (0.9),
// oracle {nx, nz, nrot, depth_tolerance}, segmentation (perception/segmentation.hpp's options).
#include <string>

#include "laxray/engine/scene.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/perception/occupancy.hpp"
#include "laxray/perception/segmentation.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/tools/plot.hpp"

namespace laxray {

constexpr const char* kSetupFormat = "laxray.setup/1";
constexpr const char* kPlanFormat = "laxray.plan/1";
constexpr const char* kPlanStateFormat = "laxray.plan-state/2";

struct PlanSetup {
  Camera camera;
  Shelf shelf;
  TargetShape target;
  double blade_thickness = 0.01;
  CandidateOptions candidates;
  double reveal = kDefaultReveal;  // estimated visible fraction at which plan reports "revealed"
  PoseGrid grid;
  OccupancyOptions occupancy;
  SegmentationOptions segmentation;
};

PlanSetup plan_setup_from_json(const Json& json, const std::string& source);
Json plan_setup_to_json(const PlanSetup& setup);
// the set-up a robot would have for a simulated scene (its camera, shelf, target, blade)
PlanSetup plan_setup_for_scene(const Scene& scene);

struct PlanRequest {
  std::string setup, depth, color, labels, state, policy;
  int target_label = -1;  // with labels: the id of the target's pixels (-1: from colour)
  int horizon = 1;        // DER-n's n with policy "der"
};

struct PlanOutcome {
  Json plan;           // plan.json
  Image8 picture;      // plan.png
  Image8 labels;       // labels.png: the observation's occluder labels (0 = none)
  Image8 target_mask;  // target_mask.png: 255 where the target is seen
  Json state;          // the updated state file
  bool write_state = false;
  std::string summary;  // one line for stdout
};

// reads and checks every input, decides; writes nothing (laxray::Error naming the file or
// field on bad input)
PlanOutcome run_plan(const PlanRequest& request);

}  // namespace laxray
