#pragma once
// The learned perception's dataset (paper §IV-A): seeded scenes with the target placed first
// and N ~ U(min, max) occluders, each seen from `views` cameras drawn from a box of camera
// poses around the bench camera (a pool of poses sampled once, so that the oracle's tables are
// built once per pose); per view the network input (perception/net_input.hpp)
// and the exact oracle's distribution for each of the five target aspect ratios.
//
// Predicted tuples: after each real view, `predicted` more tuples show what DER-n feeds the
// perception: the view after a chain of 1 or 2 random candidate pushes, predicted from the
// image alone (perception/predict.hpp), labelled with the oracle's PredictMode::kHypothetical
// distribution (all zero when the prediction leaves the target nowhere to hide). meta.json
// records the kind and the chosen candidate indices, so a tuple can be rebuilt.
//
// Splits: "train" and "val" share the training object families, split 4:1 by scene (scene k
// is validation when k % 5 == 4, so no scene has views in both); "test" uses occluder shapes
// never used in training (DatasetConfig::test_generator). Scene k of a split draws everything
// from stream_key(seed, {split, k, ...}): the files are the same for any thread count.
//
// Layout of DIR (format laxray.dataset/1, read with numpy alone; see scripts/fcn_data.py):
//   dataset.json          configuration, counts, file list
//   <split>/depth.npy     (N, H, W) uint16, nearest depth per block in mm, 0 = missing
//   <split>/mask.npy      (N, H, W) uint8, 1 where the target is seen
//   <split>/label.npy     (N, 5, H, W) uint8, oracle distribution per aspect ratio
//                         (kTargetAspectRatios order), scaled so its maximum is 255 (or all
//                         zero: a predicted tuple whose hypothetical distribution is empty)
//   <split>/meta.json     per tuple: scene, view, scene seed, occluders, true aspect ratio,
//                         visible fraction, camera (pool index), consistent poses per ratio,
//                         kind ("observed" or "predicted"), pushes (candidate indices),
//                         zero_label per ratio (the hypothetical distribution is all zero)
// Tuple order: scene slot, view, then the observed tuple followed by its predicted ones.
// Every file is written to a temporary name and renamed when complete.
#include <cstdint>
#include <functional>
#include <string>

#include "laxray/engine/generator.hpp"
#include "laxray/tools/random_footprints.hpp"

namespace laxray {

constexpr const char* kDatasetFormat = "laxray.dataset/1";

struct CameraRange {
  double x_min = -0.04, x_max = 0.04;    // m, shelf frame
  double y_min = 0.07, y_max = 0.13;     // m
  double z_min = -0.48, z_max = -0.42;   // m
  double yaw_min = -4, yaw_max = 4;      // degrees
  double pitch_min = -3, pitch_max = 6;  // degrees (positive looks down)
};

// where a split's occluders come from: the generator's families (the paper's cuboids and
// cylinders, sized by GeneratorConfig::objects) or random extruded convex and non-convex
// footprints (tools/random_footprints.hpp)
enum class OccluderFamily { kPaper, kRandomFootprints };
const char* occluder_family_name(OccluderFamily family);
// "paper" or "random_footprints"; anything else: laxray::Error naming `field`
OccluderFamily parse_occluder_family(const std::string& name, const std::string& field);

struct DatasetConfig {
  int scenes = 6000;       // train + validation scenes
  int test_scenes = 2000;  // held-out-shape scenes
  int views = 5;           // camera poses per scene
  int predicted = 1;       // predicted-observation tuples after each real view
  int camera_pool = 48;    // poses sampled once from `cameras`; each view draws one of them
  int min_occluders = 10, max_occluders = 20;
  int net_width = 128, net_height = 128;
  uint64_t seed = 0;
  int threads = 0;  // 0 = OpenMP default
  CameraRange cameras;
  GeneratorConfig generator;       // train/val families; occluders, aspect ratio set per scene
  GeneratorConfig test_generator;  // test families (set by default_dataset_config)
  OccluderFamily family = OccluderFamily::kPaper;       // train/val occluders
  OccluderFamily test_family = OccluderFamily::kPaper;  // test occluders
  RandomFootprintPrior random_footprints;               // the kRandomFootprints family's shapes
};

// the documented defaults: bench camera and shelf, the paper's families for train/val, and for
// test pentagonal prisms and taller, wider cuboids (families and sizes not in training)
DatasetConfig default_dataset_config();
// The stacked family (`laxray dataset --stacked`): both generators' stacked family
// (engine/generator.hpp, its default stacked_* settings), the camera pool drawn around the
// stacked camera (x, z and yaw as around the bench camera; height +-0.03 m and pitch +-4
// degrees around the stacked camera's), 5-15 occluders (6-16 objects). The families and sizes
// of the splits stay the configuration's.
void make_dataset_stacked(DatasetConfig& config);
// the configuration of a training family: "paper" is default_dataset_config(); with
// "random_footprints" train and validation draw random footprints and the test split is Table
// I's own occluders (the bench generator's cuboids and cylinders, unseen in training), so its
// IoU is the network's on Table I's shapes. Error naming `field` for another name.
DatasetConfig dataset_config_for_family(const std::string& family, const std::string& field);

// progress(done scenes, total scenes); called from one thread at a time
void write_dataset(const DatasetConfig& config, const std::string& dir,
                   const std::function<void(int, int)>& progress = {});

}  // namespace laxray
