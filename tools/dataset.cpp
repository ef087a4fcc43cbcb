#include "laxray/tools/dataset.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <mutex>

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/perception/net_input.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/candidates.hpp"

namespace laxray {

namespace {

enum Split { kTrain = 0, kVal = 1, kTest = 2 };
const char* const kSplitNames[] = {"train", "val", "test"};
constexpr int kRatios = 5;

struct TupleMeta {
  int scene = 0, view = 0, occluders = 0;
  uint64_t scene_seed = 0;
  double aspect_ratio = 0, visible_fraction = 0;
  int camera_index = 0;  // into dataset.json's camera_pool
  std::array<int, kRatios> consistent{};
  bool predicted = false;
  std::vector<int> pushes;  // candidate index chosen at each predicted step
  std::array<bool, kRatios> zero_label{};
};

// The oracle's silhouette tables (83 % of the time when built per view) depend on camera and
// target only: views take their camera from a pool sampled once, and each (pose, aspect
// ratio) table is built once, by the first thread that needs it, then shared read-only.
struct CameraPool {
  std::vector<Camera> cameras;                                 // (pool size)
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;  // (pool size x 5)
  std::unique_ptr<std::once_flag[]> built;                     // (pool size x 5)
  std::vector<std::vector<float>> empty_depth;                 // (pool size) x (H x W)
  std::unique_ptr<std::once_flag[]> empty_built;               // (pool size)

  const std::vector<float>& empty_shelf(int camera, const Shelf& shelf) {
    const size_t i = static_cast<size_t>(camera);
    std::call_once(empty_built[i], [&] { empty_depth[i] = empty_shelf_depth(cameras[i], shelf); });
    return empty_depth[i];
  }

  const std::shared_ptr<const SilhouetteCache>& cache(int camera, int ratio, const Shelf& shelf) {
    const size_t i = static_cast<size_t>(camera) * kRatios + static_cast<size_t>(ratio);
    std::call_once(built[i], [&] {
      caches[i] = std::make_shared<const SilhouetteCache>(
          cameras[static_cast<size_t>(camera)], shelf,
          target_for_aspect_ratio(kTargetAspectRatios[ratio]), PoseGrid{});
    });
    return caches[i];
  }
};

// one split's open output files and per-tuple metadata
struct SplitWriter {
  std::unique_ptr<NpyRecordWriter> depth, mask, label;
  std::vector<TupleMeta> meta;
};

void check_config(const DatasetConfig& c) {
  if (c.scenes < 5) throw Error("dataset: --scenes must be >= 5 (one validation scene in five)");
  if (c.test_scenes < 0) throw Error("dataset: --test-scenes must be >= 0");
  if (c.views < 1 || c.views > 100) throw Error("dataset: views must be in [1, 100]");
  if (c.predicted < 0 || c.predicted > 20) throw Error("dataset: --predicted must be in [0, 20]");
  if (c.camera_pool < 1 || c.camera_pool > 1000)
    throw Error("dataset: camera pool size must be in [1, 1000]");
  if (c.min_occluders < 0 || c.max_occluders < c.min_occluders)
    throw Error("dataset: occluder range must satisfy 0 <= min <= max");
  if (c.net_width < 8 || c.net_height < 8 || c.net_width > c.generator.camera.width ||
      c.net_height > c.generator.camera.height)
    throw Error("dataset: network input size must be >= 8 and at most the camera's size");
  const CameraRange& r = c.cameras;
  for (double v : {r.x_min, r.x_max, r.y_min, r.y_max, r.z_min, r.z_max, r.yaw_min, r.yaw_max,
                   r.pitch_min, r.pitch_max})
    if (!std::isfinite(v)) throw Error("dataset: camera range values must be finite");
  if (r.x_max < r.x_min || r.y_max < r.y_min || r.z_max < r.z_min || r.yaw_max < r.yaw_min ||
      r.pitch_max < r.pitch_min)
    throw Error("dataset: camera range needs min <= max");
}

Camera sample_camera(const Camera& base, const CameraRange& r, Rng& rng) {
  Camera c = base;
  c.position = {rng.uniform(r.x_min, r.x_max), rng.uniform(r.y_min, r.y_max),
                rng.uniform(r.z_min, r.z_max)};
  c.yaw_deg = rng.uniform(r.yaw_min, r.yaw_max);
  c.pitch_deg = rng.uniform(r.pitch_min, r.pitch_max);
  return c;
}

Json camera_json(const Camera& c) {
  return Json{{"position", c.position}, {"yaw_deg", c.yaw_deg}, {"pitch_deg", c.pitch_deg}};
}

Json pool_json(const std::vector<Camera>& cameras) {
  Json out = Json::array();
  for (const Camera& c : cameras) out.push_back(camera_json(c));
  return out;
}

Json meta_json(const DatasetConfig& config, Split split, const std::vector<TupleMeta>& meta) {
  Json tuples = Json::array();
  for (const TupleMeta& m : meta)
    tuples.push_back(Json{{"scene", m.scene},
                          {"view", m.view},
                          {"scene_seed", m.scene_seed},
                          {"occluders", m.occluders},
                          {"target_aspect_ratio", m.aspect_ratio},
                          {"visible_fraction", m.visible_fraction},
                          {"camera", m.camera_index},
                          {"consistent_poses", m.consistent},
                          {"kind", m.predicted ? "predicted" : "observed"},
                          {"pushes", m.pushes},
                          {"zero_label", m.zero_label}});
  return Json{{"format", kDatasetFormat},  {"split", kSplitNames[split]}, {"count", meta.size()},
              {"width", config.net_width}, {"height", config.net_height}, {"tuples", tuples}};
}

// one scene's task: its split, the first of its fixed slots there, and the stream keys every
// draw of it uses, stream_key(seed, {split stream, scene, ...}) (validation scenes draw from
// the training stream)
struct SceneTask {
  const DatasetConfig& config;
  Split split;
  int scene_index, slot;
  uint64_t sp, k;
};

// a generated scene with the generator settings it was made with and its seed
struct DrawnScene {
  GeneratorConfig gen;
  uint64_t seed = 0;
  Scene scene;
};

// the scene's target aspect ratio and occluder count, then the scene itself
DrawnScene draw_scene(const SceneTask& task) {
  const DatasetConfig& config = task.config;
  Rng rng(stream_key(config.seed, {task.sp, task.k}));
  DrawnScene d;
  d.gen = task.split == kTest ? config.test_generator : config.generator;
  GeneratorConfig& gen = d.gen;
  gen.target_aspect_ratio = kTargetAspectRatios[rng.uniform_int(0, kRatios - 1)];
  gen.occluders = static_cast<int>(rng.uniform_int(config.min_occluders, config.max_occluders));
  gen.max_visible_fraction = 1.0;  // partly seen targets are part of the task
  d.seed = stream_key(config.seed, {task.sp, task.k, 1});
  // a crowded draw the shelf cannot hold loses occluders one at a time (same seed, so still
  // deterministic); the metadata records the count used
  gen.max_attempts = 40;
  for (;;) {
    try {
      const OccluderFamily family = task.split == kTest ? config.test_family : config.family;
      d.scene = family == OccluderFamily::kRandomFootprints
                    ? generate_scene(gen, d.seed, random_footprint_draw(config.random_footprints))
                    : generate_scene(gen, d.seed);
      break;
    } catch (const Error&) {
      if (gen.occluders <= config.min_occluders / 2) throw;
      --gen.occluders;
    }
  }
  return d;
}

// one view of the scene: its pool camera, the model seen from it, the real observation and
// the metadata its tuples share
struct View {
  int index = 0, camera = 0;
  SceneModel model;
  Observation obs;
  TupleMeta meta;
};

// the view's camera drawn from the pool, the scene rendered from it
View render_view(const SceneTask& task, const DrawnScene& drawn, int view, const CameraPool& pool) {
  Rng view_rng(stream_key(task.config.seed, {task.sp, task.k, 2, static_cast<uint64_t>(view)}));
  View v;
  v.index = view;
  v.camera =
      static_cast<int>(view_rng.uniform_int(0, static_cast<int64_t>(pool.cameras.size()) - 1));
  v.model = drawn.scene.model;
  v.model.camera = pool.cameras[static_cast<size_t>(v.camera)];
  Renderer renderer(v.model);
  renderer.set_state(drawn.scene.state);
  Frame frame;
  renderer.render(frame);
  v.obs = make_observation(v.model, frame);

  TupleMeta& m = v.meta;
  m.scene = task.scene_index;
  m.view = view;
  m.occluders = drawn.gen.occluders;
  m.scene_seed = drawn.seed;
  m.aspect_ratio = drawn.gen.target_aspect_ratio;
  m.visible_fraction = target_visible_fraction(v.model, drawn.scene.state, frame);
  m.camera_index = v.camera;
  return v;
}

// the view's tuples before labelling: images[j] and metas[j], j = 0 the real view
struct ViewTuples {
  std::vector<Observation> images;  // (1 + predicted): the real view, then predictions
  std::vector<TupleMeta> metas;     // (1 + predicted)
};

// the real view first, then `predicted` views after random pushes (predict_after_push)
ViewTuples predict_views(const SceneTask& task, const View& v, CameraPool& pool) {
  const int per_view = 1 + task.config.predicted;
  ViewTuples t;
  t.images.assign(1, v.obs);
  t.metas.assign(static_cast<size_t>(per_view), v.meta);
  Rng push_rng(stream_key(task.config.seed, {task.sp, task.k, 4, static_cast<uint64_t>(v.index)}));
  for (int j = 1; j < per_view; ++j) {
    Observation current = v.obs;
    TupleMeta& pm = t.metas[static_cast<size_t>(j)];
    pm.predicted = true;
    const int chain = static_cast<int>(push_rng.uniform_int(1, 2));
    for (int step = 0; step < chain; ++step) {
      const std::vector<PushAction> cands =
          candidate_pushes(current, estimate_objects(current), CandidateOptions{});
      if (cands.empty()) break;
      const int c =
          static_cast<int>(push_rng.uniform_int(0, static_cast<int64_t>(cands.size()) - 1));
      current = predict_after_push(current, pool.empty_shelf(v.camera, v.model.shelf),
                                   cands[static_cast<size_t>(c)]);
      pm.pushes.push_back(c);
    }
    t.images.push_back(std::move(current));
  }
  return t;
}

// the oracle's distribution for every aspect ratio: the real view as the oracle perception
// gives it, the predicted ones as DER-n asks for them (kHypothetical, after the real one);
// labels[j] is (5 x nh x nw), each channel scaled to max 255 (all zero without mass)
std::vector<std::vector<uint8_t>> label_views(const DatasetConfig& config, const View& v,
                                              CameraPool& pool, ViewTuples& t) {
  const int nw = config.net_width, nh = config.net_height;
  const size_t plane = static_cast<size_t>(nw) * nh;
  const size_t per_view = t.metas.size();
  std::vector<std::vector<uint8_t>> labels(per_view, std::vector<uint8_t>(kRatios * plane));
  for (int r = 0; r < kRatios; ++r) {
    OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, pool.cache(v.camera, r, v.model.shelf));
    for (size_t j = 0; j < per_view; ++j) {
      Observation& img = t.images[j];
      img.target = target_for_aspect_ratio(kTargetAspectRatios[r]);
      const Occupancy occ =
          oracle.predict(img, j == 0 ? PredictMode::kObserved : PredictMode::kHypothetical);
      TupleMeta& tm = t.metas[j];
      tm.consistent[static_cast<size_t>(r)] = occ.consistent_poses;
      const std::vector<double> reduced = reduce_sum(occ.p2d, occ.width, occ.height, nw, nh);
      const double peak = *std::max_element(reduced.begin(), reduced.end());
      tm.zero_label[static_cast<size_t>(r)] = !(peak > 0);
      uint8_t* lab = labels[j].data() + r * plane;
      for (size_t i = 0; i < plane; ++i)
        lab[i] = peak > 0 ? static_cast<uint8_t>(std::lround(255.0 * reduced[i] / peak)) : 0;
    }
  }
  return labels;
}

// one tuple's network input planes, reused from tuple to tuple of a scene
struct InputPlanes {
  std::vector<uint16_t> depth_mm;
  std::vector<uint8_t> mask;
};

// the view's tuples into their fixed records: slot, view, then the observed tuple followed by
// its predicted ones
void write_view_tuples(const SceneTask& task, const View& v, const ViewTuples& t,
                       const std::vector<std::vector<uint8_t>>& labels, InputPlanes& planes,
                       SplitWriter& out) {
  const DatasetConfig& config = task.config;
  const int nw = config.net_width, nh = config.net_height;
  const size_t plane = static_cast<size_t>(nw) * nh;
  const int per_view = 1 + config.predicted;
  for (int j = 0; j < per_view; ++j) {
    // the network input, depth in millimetres
    const std::vector<float> input = net_input(t.images[static_cast<size_t>(j)], nw, nh);
    for (size_t i = 0; i < plane; ++i) {
      planes.depth_mm[i] = static_cast<uint16_t>(std::min(65535.0, std::round(input[i] * 1000.0)));
      planes.mask[i] = input[plane + i] > 0 ? 1 : 0;
    }
    const int64_t index = (static_cast<int64_t>(task.slot) * config.views + v.index) * per_view + j;
    out.depth->write(index, planes.depth_mm.data());
    out.mask->write(index, planes.mask.data());
    out.label->write(index, labels[static_cast<size_t>(j)].data());
    out.meta[static_cast<size_t>(index)] = t.metas[static_cast<size_t>(j)];
  }
}

// the tuples of one scene, written into its split's files at the scene's fixed slots
void write_scene(const DatasetConfig& config, Split split, int scene_index, int slot,
                 CameraPool& pool, SplitWriter& out) {
  const uint64_t sp = static_cast<uint64_t>(split == kVal ? kTrain : split);
  const SceneTask task{config, split, scene_index, slot, sp, static_cast<uint64_t>(scene_index)};
  const DrawnScene drawn = draw_scene(task);
  const size_t plane = static_cast<size_t>(config.net_width) * config.net_height;
  InputPlanes planes{std::vector<uint16_t>(plane), std::vector<uint8_t>(plane)};
  for (int view = 0; view < config.views; ++view) {
    const View v = render_view(task, drawn, view, pool);
    ViewTuples tuples = predict_views(task, v, pool);
    const std::vector<std::vector<uint8_t>> labels = label_views(config, v, pool, tuples);
    write_view_tuples(task, v, tuples, labels, planes, out);
  }
}

using SplitCounts = std::array<int, 3>;           // scenes per split (kSplitNames order)
using SplitWriters = std::array<SplitWriter, 3>;  // (kSplitNames order)

// every split's folder and its open record files, sized for its tuples
void open_split_writers(const DatasetConfig& config, const std::string& dir,
                        const SplitCounts& counts, SplitWriters& writers) {
  for (int s = 0; s < 3; ++s) {
    const std::string sub = dir + "/" + kSplitNames[s];
    ensure_output_dir(sub);
    const int64_t n = static_cast<int64_t>(counts[s]) * config.views * (1 + config.predicted);
    const int64_t h = config.net_height, w = config.net_width;
    writers[s].depth =
        std::make_unique<NpyRecordWriter>(sub + "/depth.npy", "<u2", std::vector<int64_t>{n, h, w});
    writers[s].mask =
        std::make_unique<NpyRecordWriter>(sub + "/mask.npy", "|u1", std::vector<int64_t>{n, h, w});
    writers[s].label = std::make_unique<NpyRecordWriter>(sub + "/label.npy", "|u1",
                                                         std::vector<int64_t>{n, kRatios, h, w});
    writers[s].meta.resize(static_cast<size_t>(n));
  }
}

// the camera pool's poses, each from its own stream, with its (still empty) shared tables
CameraPool make_camera_pool(const DatasetConfig& config) {
  CameraPool pool;
  for (int p = 0; p < config.camera_pool; ++p) {
    Rng rng(stream_key(config.seed, {3, static_cast<uint64_t>(p)}));
    pool.cameras.push_back(sample_camera(config.generator.camera, config.cameras, rng));
  }
  pool.caches.resize(pool.cameras.size() * kRatios);
  pool.built = std::make_unique<std::once_flag[]>(pool.caches.size());
  pool.empty_depth.resize(pool.cameras.size());
  pool.empty_built = std::make_unique<std::once_flag[]>(pool.cameras.size());
  return pool;
}

// scene task t: train/val scenes 0 .. scenes-1 (scene t is validation when t % 5 == 4), then
// the test scenes
void write_scene_task(const DatasetConfig& config, int t, CameraPool& pool, SplitWriters& writers) {
  if (t < config.scenes) {
    const bool val = t % 5 == 4;
    const int slot = val ? t / 5 : (t / 5) * 4 + t % 5;
    write_scene(config, val ? kVal : kTrain, t, slot, pool, writers[val ? kVal : kTrain]);
  } else {
    const int k = t - config.scenes;
    write_scene(config, kTest, k, k, pool, writers[kTest]);
  }
}

// one task per scene, in parallel; the first failed task (by index) is thrown once all are done
void write_all_scenes(const DatasetConfig& config, CameraPool& pool, SplitWriters& writers,
                      const std::function<void(int, int)>& progress) {
  const int total = config.scenes + config.test_scenes;
  std::vector<std::string> errors(static_cast<size_t>(total));
  std::mutex progress_mutex;
  int done = 0;
  const int threads = config.threads > 0 ? config.threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int t = 0; t < total; ++t) {
    try {
      write_scene_task(config, t, pool, writers);
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(t)] = e.what();
    }
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress(done, total);
  }
  for (int t = 0; t < total; ++t)
    if (!errors[static_cast<size_t>(t)].empty())
      throw Error("dataset: scene task " + std::to_string(t) + ": " +
                  errors[static_cast<size_t>(t)]);
}

// every split's metadata, then its arrays moved into place
void commit_splits(const DatasetConfig& config, const std::string& dir, SplitWriters& writers) {
  for (int s = 0; s < 3; ++s) {
    const std::string sub = dir + "/" + kSplitNames[s];
    write_file_atomic(sub + "/meta.json",
                      meta_json(config, static_cast<Split>(s), writers[s].meta).dump() + "\n");
    writers[s].depth->commit();
    writers[s].mask->commit();
    writers[s].label->commit();
  }
}

// dataset.json: configuration, counts, camera pool and file list
Json summary_json(const DatasetConfig& config, const SplitCounts& counts, const CameraPool& pool) {
  const CameraRange& r = config.cameras;
  return Json{
      {"format", kDatasetFormat},
      {"version", LAXRAY_VERSION},
      {"seed", config.seed},
      {"scenes", config.scenes},
      {"test_scenes", config.test_scenes},
      {"views", config.views},
      {"predicted_per_view", config.predicted},
      {"camera_pool", pool_json(pool.cameras)},
      {"occluders", {config.min_occluders, config.max_occluders}},
      {"width", config.net_width},
      {"height", config.net_height},
      {"aspect_ratios", std::vector<double>(kTargetAspectRatios, kTargetAspectRatios + kRatios)},
      {"counts",
       {{"train", counts[0] * config.views * (1 + config.predicted)},
        {"val", counts[1] * config.views * (1 + config.predicted)},
        {"test", counts[2] * config.views * (1 + config.predicted)}}},
      {"camera_range",
       {{"x", {r.x_min, r.x_max}},
        {"y", {r.y_min, r.y_max}},
        {"z", {r.z_min, r.z_max}},
        {"yaw_deg", {r.yaw_min, r.yaw_max}},
        {"pitch_deg", {r.pitch_min, r.pitch_max}}}},
      {"generator", generator_config_to_json(config.generator)},
      {"test_generator", generator_config_to_json(config.test_generator)},
      {"family", occluder_family_name(config.family)},
      {"test_family", occluder_family_name(config.test_family)},
      {"random_footprints",
       {{"convex_probability", config.random_footprints.convex_probability},
        {"diameter",
         {config.random_footprints.diameter_min, config.random_footprints.diameter_max}},
        {"height", {config.random_footprints.height_min, config.random_footprints.height_max}},
        {"vertices",
         {config.random_footprints.vertices_min, config.random_footprints.vertices_max}},
        {"star_inner", config.random_footprints.star_inner},
        {"partition", "CGAL optimal_convex_partition_2; each piece an object"}}},
      {"files",
       {{"depth.npy", "(N, H, W) uint16 nearest depth per block, mm, 0 = missing"},
        {"mask.npy", "(N, H, W) uint8 1 = target seen"},
        {"label.npy",
         "(N, 5, H, W) uint8 oracle distribution per aspect ratio, max = 255 (0 = no mass)"},
        {"meta.json", "per-tuple metadata"}}}};
}

}  // namespace

DatasetConfig default_dataset_config() {
  DatasetConfig c;
  c.test_generator = c.generator;
  c.test_generator.objects.cylinder_sides = 5;  // pentagonal prisms instead of 16-gon cylinders
  c.test_generator.objects.cylinder_radius_min = 0.02;
  c.test_generator.objects.cylinder_radius_max = 0.055;
  c.test_generator.objects.cylinder_height_min = 0.08;
  c.test_generator.objects.cylinder_height_max = 0.24;
  c.test_generator.objects.cuboid_side_min = 0.03;  // wider and taller boxes than in training
  c.test_generator.objects.cuboid_side_max = 0.11;
  c.test_generator.objects.cuboid_height = 0.16;
  return c;
}

const char* occluder_family_name(OccluderFamily family) {
  return family == OccluderFamily::kRandomFootprints ? "random_footprints" : "paper";
}

OccluderFamily parse_occluder_family(const std::string& name, const std::string& field) {
  if (name == "paper") return OccluderFamily::kPaper;
  if (name == "random_footprints") return OccluderFamily::kRandomFootprints;
  throw Error(field + ": unknown occluder family \"" + name +
              "\" (known: paper, random_footprints)");
}

DatasetConfig dataset_config_for_family(const std::string& family, const std::string& field) {
  DatasetConfig c = default_dataset_config();
  if (parse_occluder_family(family, field) == OccluderFamily::kRandomFootprints) {
    c.family = OccluderFamily::kRandomFootprints;
    c.test_family = OccluderFamily::kPaper;
    c.test_generator = c.generator;  // Table I's cuboids and cylinders, as the bench draws them
  }
  return c;
}

void make_dataset_stacked(DatasetConfig& c) {
  c.generator.stacked = c.test_generator.stacked = true;
  const Camera cam = scene_camera(c.generator);
  c.cameras.y_min = cam.position[1] - 0.03;
  c.cameras.y_max = cam.position[1] + 0.03;
  c.cameras.z_min = cam.position[2] - 0.03;
  c.cameras.z_max = cam.position[2] + 0.03;
  c.cameras.pitch_min = cam.pitch_deg - 4;
  c.cameras.pitch_max = cam.pitch_deg + 4;
  c.min_occluders = 5;
  c.max_occluders = 15;
}

void write_dataset(const DatasetConfig& config, const std::string& dir,
                   const std::function<void(int, int)>& progress) {
  check_config(config);
  validate_random_footprint_prior(config.random_footprints);
  ensure_output_dir(dir);
  const int val_scenes = config.scenes / 5;
  const SplitCounts counts = {config.scenes - val_scenes, val_scenes, config.test_scenes};
  SplitWriters writers;
  open_split_writers(config, dir, counts, writers);
  CameraPool pool = make_camera_pool(config);
  write_all_scenes(config, pool, writers, progress);

  // everything succeeded: metadata, then move the arrays into place
  commit_splits(config, dir, writers);
  write_file_atomic(dir + "/dataset.json", summary_json(config, counts, pool).dump(2) + "\n");
}

}  // namespace laxray
