#pragma once
// What a policy is allowed to see: the images of one observation plus what a robot knows
// without looking (camera, shelf geometry, target shape, blade). Nothing here refers to the
// simulator; the same type is filled from a real RGB-D camera's images. (CMake refuses any
// policies/ file that includes a simulator header.)
#include <cstddef>
#include <cstdint>
#include <vector>

#include "laxray/base/shelf.hpp"

namespace laxray {

// object labels in Observation::labels; 0 = no object (shelf, background, unknown)
constexpr uint8_t kNoObject = 0;

// the seen share of the target that counts as revealed: the paper's protocol (§VI-A), the
// default of every struct that has one
constexpr double kDefaultReveal = 0.9;
// the pushes a search may make before it fails: the paper's Table I budget, likewise
constexpr int kDefaultMaxActions = 10;

struct Observation {
  Camera camera;
  Shelf shelf;
  TargetShape target;
  double blade_thickness = 0.01;  // m
  // the task's goal, which the robot is told: the seen share of the target that counts as
  // revealed (the simulator's run sets it from its success threshold), in (0, 1]
  double reveal = kDefaultReveal;

  std::vector<float> depth;          // (height x width) camera z in metres, 0 = missing
  std::vector<uint8_t> labels;       // (height x width) object label, kNoObject elsewhere;
                                     // the target's pixels carry kNoObject here
  std::vector<uint8_t> target_mask;  // (height x width) 1 where the target is seen

  // where the images come from, for misuse checks only (a policy fed a new episode without a
  // reset): the simulator's episode id and step index; 0 / -1 when unknown (a real camera).
  // Never an input of a decision.
  uint64_t episode = 0;
  int step = -1;

  int width() const { return camera.width; }
  int height() const { return camera.height; }
  size_t pixels() const { return static_cast<size_t>(camera.width) * camera.height; }
};

// Throws laxray::Error when the images do not match the camera's size, a depth is NaN, Inf or
// negative, the target shape is empty or reveal is outside (0, 1].
void validate_observation(const Observation& obs);

// depth of the empty shelf (the farthest any surface can be), (height x width), 0 where a ray
// leaves without meeting a shelf board
std::vector<float> empty_shelf_depth(const Camera& camera, const Shelf& shelf);

}  // namespace laxray
