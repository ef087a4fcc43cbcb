#pragma once
// Sensor noise in the simulator's observation model (beyond the paper): what a real RGB-D
// camera and a real segmentation get wrong, applied to the observation a policy sees (never to
// the simulator's truth: success is still measured on the noise-free render).
//
//   depth      Gaussian, sigma(z) = depth_sigma_base + depth_sigma_quadratic * z^2 (m), as
//              structured-light sensors do; applied to every pixel with depth
//   dropout    missing depth (0) with probability dropout_edge_probability on pixels within
//              dropout_edge_radius pixels of a depth edge (a 4-neighbour step over
//              dropout_edge_threshold m in the true depth), and dropout_probability elsewhere
//   merge      each pair of touching occluder masks is merged (the higher label takes the
//              lower) with probability merge_probability
//   split      each occluder mask is cut at a uniform column of its middle half with
//              probability split_probability; its right part gets an unused label
//   erode      every mask (occluders and target) loses erode_pixels layers of boundary pixels
//   camera     the true camera is offset from the calibrated one (which the policy believes)
//              by N(0, camera_position_sigma) m per axis and N(0, camera_angle_sigma_deg) on
//              yaw and pitch, once per rollout (a calibration error)
//
// Every draw comes from a stream stream_key(seed, {rollout key, step, component}) (rng.hpp):
// the bench's rollout key is the scene's seed, so every policy meets the same noise on the same
// scene at the same step, for any thread count. An all-zero model is no noise at all (and the
// rollout takes the noise-free path byte for byte).
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"

namespace laxray {

constexpr const char* kNoiseFormat = "laxray.noise/1";

struct NoiseModel {
  uint64_t seed = 0;
  double depth_sigma_base = 0, depth_sigma_quadratic = 0;
  double dropout_edge_probability = 0, dropout_probability = 0;
  int dropout_edge_radius = 1;
  double dropout_edge_threshold = 0.02;
  double merge_probability = 0, split_probability = 0;
  int erode_pixels = 0;
  double camera_position_sigma = 0, camera_angle_sigma_deg = 0;

  bool enabled() const;
  bool jitters_camera() const { return camera_position_sigma > 0 || camera_angle_sigma_deg > 0; }
};

// its keys as a noise file's (scenarios/noise/*.json; "format", "description" and "comment"
// are the file's own)
const OptionTable<NoiseModel>& noise_option_table();

// the calibrated camera moved by the model's pose jitter (stream {rollout_key, 0, kCamera})
Camera jitter_camera(const Camera& calibrated, const NoiseModel& noise, uint64_t rollout_key);

// depth noise, dropout, merge, split and erosion on one observation (step `step` of a rollout)
void apply_observation_noise(Observation& obs, const NoiseModel& noise, uint64_t rollout_key,
                             int step);

}  // namespace laxray
