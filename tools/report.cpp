#include "laxray/tools/report.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/tools/filmstrip.hpp"
#include "laxray/tools/report_assets.hpp"

namespace laxray {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// a rollout's image, relative to the report folder: img/<policy>/o<occluders>-s<scene>.png
std::string image_path(const RolloutRecord& r) {
  return "img/" + r.policy + "/o" + std::to_string(r.occluders) + "-s" + std::to_string(r.scene) +
         ".png";
}

// the frames the page shows (report_rollout_json's rule): after no_action the final view
// repeats the last decision's image, so it is left out
size_t shown_frames(const RolloutResult& r) {
  return r.termination == "no_action" && !r.frames.empty() ? r.frames.size() - 1 : r.frames.size();
}

// an existing out_dir may be replaced only when it is empty or an earlier report
void check_report_dir(const std::string& out_dir) {
  const fs::path p(out_dir);
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw Error("--out " + out_dir + ": folder " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK) != 0)
    throw Error("--out " + out_dir + ": folder " + parent.string() + " is not writable");
  if (!fs::exists(p, ec)) return;
  if (!fs::is_directory(p, ec)) throw Error("--out " + out_dir + " exists and is not a folder");
  const bool empty = fs::is_empty(p, ec);
  const bool report = fs::exists(p / "data.js", ec) && fs::exists(p / "index.html", ec);
  if (!empty && !report)
    throw Error("--out " + out_dir +
                " is a folder that holds something other than a report; refusing to replace it");
}

// move the finished temporary folder into place (the old report, if any, is removed after)
void move_into_place(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(out, ec)) {
    old = out.string() + ".old." + std::to_string(::getpid());
    fs::rename(out, old, ec);
    if (ec) throw Error(out.string() + ": cannot move the earlier report aside");
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, out, ec);
    throw Error(out.string() + ": cannot move the finished report into place");
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

uintmax_t folder_bytes(const fs::path& dir) {
  uintmax_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total += e.file_size();
  return total;
}

// removes the temporary folder unless released (any error on the way leaves nothing behind)
struct TempDir {
  fs::path path;
  bool keep = false;
  ~TempDir() {
    std::error_code ec;
    if (!keep && !path.empty()) fs::remove_all(path, ec);
  }
};

// the result's configuration; a policy this build does not know (renamed, removed) is named
// with the file
BenchConfig load_bench_config(const Json& result, const std::string& source) {
  try {
    return bench_config_from_result(result, source);
  } catch (const Error& e) {
    const std::string m = e.what();
    throw Error(m.rfind(source, 0) == 0 ? m : source + ": " + m);
  }
}

// the task index of each record: every record must be a task of its configuration, appear
// once, and carry that task's scene seed
std::vector<size_t> match_records_to_tasks(const BenchConfig& cfg,
                                           const std::vector<BenchTask>& tasks,
                                           const std::vector<RolloutRecord>& records,
                                           const std::string& source) {
  const std::map<BenchTaskKey, size_t> index = bench_task_index(cfg, tasks);
  std::vector<char> seen(tasks.size(), 0);
  std::vector<size_t> task_of(records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    const RolloutRecord& r = records[i];
    const BenchTaskKey key{r.policy, r.occluders, r.scene};
    auto it = index.find(key);
    if (it == index.end())
      throw Error(source + ": " + describe_rollout(key) + " is not part of its configuration");
    if (seen[it->second]) throw Error(source + ": " + describe_rollout(key) + " appears twice");
    if (r.scene_seed != tasks[it->second].scene_seed)
      throw Error(source + ": " + describe_rollout(key) + " has another scene seed");
    seen[it->second] = 1;
    task_of[i] = it->second;
  }
  return task_of;
}

// the scenes the rollouts ran on, each generated once, and their silhouette caches
struct ReportScenes {
  std::map<std::pair<int, int>, size_t> slot;  // (occluders, scene) -> scenes index
  std::vector<Scene> scenes;
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  std::vector<size_t> cache_of;  // (scenes): index into caches
};

// each scene generated once, in parallel, in the order the records first name it; then its
// cache, in that order
ReportScenes build_report_scenes(const BenchConfig& cfg, const std::vector<BenchTask>& tasks,
                                 const std::vector<size_t>& task_of, int threads) {
  ReportScenes out;
  std::vector<const BenchTask*> scene_tasks;
  for (size_t t : task_of) {
    const BenchTask& task = tasks[t];
    if (out.slot.emplace(std::make_pair(task.occluders_index, task.scene), scene_tasks.size())
            .second)
      scene_tasks.push_back(&task);
  }
  std::vector<Scene>& scenes = out.scenes;
  scenes.resize(scene_tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long u = 0; u < static_cast<long>(scene_tasks.size()); ++u) {
    const BenchTask& t = *scene_tasks[static_cast<size_t>(u)];
    scenes[static_cast<size_t>(u)] = generate_bench_scene(
        cfg, cfg.occluders[static_cast<size_t>(t.occluders_index)], t.scene_seed);
  }
  out.cache_of.resize(scenes.size());
  for (size_t u = 0; u < scenes.size(); ++u)
    out.cache_of[u] = bench_silhouette_cache(out.caches, scenes[u], cfg.pose_grid);
  return out;
}

// the temporary folder beside out_dir (a stale one of this process cleared), with one image
// folder per policy; the caller's TempDir removes it on any error
void prepare_temp_dir(TempDir& tmp, const std::string& out_dir,
                      const std::vector<std::string>& policies) {
  tmp.path = fs::path(out_dir).string() + ".tmp." + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(tmp.path, ec);
  for (const std::string& p : policies) ensure_output_dir((tmp.path / "img" / p).string());
}

// what every re-run reads
struct RerunContext {
  const Json& result;
  const std::string& source;
  const BenchConfig& cfg;
  const std::vector<RolloutRecord>& records;
  const std::vector<BenchTask>& tasks;
  const std::vector<size_t>& task_of;  // (records): index into tasks
  const ReportScenes& scenes;
  const std::shared_ptr<const FcnModel>& fcn_model;
  const fs::path& tmp;  // the temporary report folder
  const ReportOptions& options;
};

// one re-run rollout: its page entry, its shown frames and its filmstrip's height
struct Rerun {
  Json entry;
  long frames = 0;
  int height = 0;
};

// re-run rollout i with its frames; check its hash; write its filmstrip
Rerun rerun_rollout(const RerunContext& c, size_t i) {
  const RolloutRecord& rec = c.records[i];
  const BenchTask& task = c.tasks[c.task_of[i]];
  const size_t u = c.scenes.slot.at({task.occluders_index, task.scene});
  const Scene& scene = c.scenes.scenes[u];
  const RolloutResult r =
      run_bench_rollout(c.cfg, rec.policy, scene, rec.scene_seed,
                        c.scenes.caches[c.scenes.cache_of[u]], c.fcn_model, true);
  const std::string hash = trace_hash(r);
  if (hash != rec.trace_hash)
    throw Error("the re-run's trace hash " + hash + " differs from the file's " + rec.trace_hash +
                ": the file came from another build (it was written by " + "version " +
                c.result.at("config").value("version", std::string("?")) +
                ") or another configuration");
  std::vector<Image8> columns;
  const size_t n = shown_frames(r);
  for (size_t f = 0; f < n; ++f)
    columns.push_back(filmstrip_column(scene.model.camera, r.frames[f]));
  const std::string image = image_path(rec);
  const Image8 strip = stack_horizontal(columns, kReportFrameGap);
  write_png8((c.tmp / image).string(), strip);
  Rerun out;
  out.entry = report_rollout_json(rec, r, image);
  out.frames = static_cast<long>(n);
  out.height = strip.height;
  return out;
}

// the re-run loop's shared state, read and written under `mutex`
struct RerunState {
  std::mutex mutex;
  std::string error;    // the failed rollout's, once one failed
  size_t error_at = 0;  // that rollout's index: the lowest that failed so far
  long done = 0;
  Clock::time_point last_progress, t_run;
};

// a progress line (done/total, ETA) at most every progress_interval seconds; under the lock
void report_progress(const ReportOptions& options, RerunState& s, size_t total) {
  if (!(options.progress && seconds_since(s.last_progress) >= options.progress_interval)) return;
  s.last_progress = Clock::now();
  const double rate = s.done / std::max(1e-9, seconds_since(s.t_run));
  char line[160];
  std::snprintf(line, sizeof line, "report: %ld/%zu rollouts re-run (%.0f%%), ETA %.0f s", s.done,
                total, 100.0 * s.done / total, (total - s.done) / rate);
  options.progress(line);
}

// every rollout's re-run, in record order
struct Reruns {
  std::vector<Json> entries;
  std::vector<long> frame_counts;
  int column_height = 0;  // every filmstrip column has the same height
};

// all rollouts re-run in parallel; once one fails the rest are skipped, and the failure of the
// lowest record index among those run is thrown
Reruns rerun_rollouts(const RerunContext& c, int threads) {
  const std::vector<RolloutRecord>& records = c.records;
  Reruns out;
  out.entries.resize(records.size());
  out.frame_counts.assign(records.size(), 0);
  RerunState state;
  state.error_at = records.size();
  state.last_progress = Clock::now();
  state.t_run = Clock::now();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long j = 0; j < static_cast<long>(records.size()); ++j) {
    const size_t i = static_cast<size_t>(j);
    const RolloutRecord& rec = records[i];
    {
      std::lock_guard<std::mutex> lock(state.mutex);
      if (!state.error.empty()) continue;
    }
    try {
      Rerun rerun = rerun_rollout(c, i);
      std::lock_guard<std::mutex> lock(state.mutex);
      out.column_height = rerun.height;
      out.entries[i] = std::move(rerun.entry);
      out.frame_counts[i] = rerun.frames;
      ++state.done;
      report_progress(c.options, state, records.size());
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(state.mutex);
      if (i < state.error_at) {
        state.error_at = i;
        state.error = c.source + ": " + describe_rollout({rec.policy, rec.occluders, rec.scene}) +
                      " (scene seed " + std::to_string(rec.scene_seed) + "): " + e.what();
      }
    }
  }
  if (!state.error.empty()) throw Error(state.error);
  return out;
}

// the page's data: protocol, cells (recomputed from the records shown), rollouts
Json report_data_json(const RerunContext& c, const Reruns& reruns) {
  const BenchConfig& cfg = c.cfg;
  const BenchSummary summary = summarize_rollouts(cfg.policies, cfg.occluders, c.records);
  Json policies = Json::array();
  for (const std::string& p : cfg.policies)
    policies.push_back(Json{{"name", p}, {"display", policy_display_name(p)}});
  const Camera& cam = c.scenes.scenes.front().model.camera;
  return Json{
      {"format", kReportFormat},
      {"source", c.source},
      {"config", c.result.at("config")},
      {"complete", c.result.value("complete", true)},
      {"policies", policies},
      {"occluders", cfg.occluders},
      {"scenes", cfg.scenes},
      {"cells", summary.cells},
      {"average", summary.average},
      {"frame", {{"width", cam.width}, {"height", reruns.column_height}, {"gap", kReportFrameGap}}},
      {"rollouts", reruns.entries}};
}

// data.js and the page's fixed files (index.html, report.css, report.js)
void write_page_files(const fs::path& dir, const Json& data) {
  write_file_atomic((dir / "data.js").string(), "window.LAXRAY_REPORT = " + data.dump() + ";\n");
  for (const ReportAsset& a : report_assets())
    write_file_atomic((dir / a.name).string(), a.content);
}

}  // namespace

Json report_rollout_json(const RolloutRecord& rec, const RolloutResult& r,
                         const std::string& image) {
  Json frames = Json::array();
  const size_t n = shown_frames(r);
  for (size_t i = 0; i < n; ++i) {
    const StepFrame& f = r.frames[i];
    const double before = i == 0 ? r.initial_visible_fraction : r.steps[i - 1].visible_fraction;
    Json j{{"visible", before}};
    if (i < r.steps.size() && r.steps[i].kind == ActionKind::kPickPlace) {
      // a pick-and-place: what was chosen and what the simulator did with it
      const StepRecord& s = r.steps[i];
      j["kind"] = "pick_place";
      j["object"] = s.object;
      j["label"] = s.pick_place.label;
      j["translation"] = {s.pick_place.dx, s.pick_place.dz};
      j["onto"] = s.pick_place.onto;
      j["outcome"] = pick_place_outcome_name(s.outcome);
      j["reason"] = s.reason;
      j["support"] = s.support;
      j["objects_moved"] = s.carried;
      j["visible_after"] = s.visible_fraction;
      j["entropy"] = s.entropy;
      j["candidates"] = s.candidates;
      j["score"] = f.score;
    } else if (i < r.steps.size()) {
      // a decision that pushed: what was chosen and what the simulator did with it
      const StepRecord& s = r.steps[i];
      j["kind"] = "push";
      j["object"] = s.object;
      j["label"] = s.action.label;
      j["blade_side"] = s.action.side < 0 ? "left" : "right";
      j["requested_distance"] = s.action.distance;
      j["actual_distance"] = s.actual_distance;
      j["objects_moved"] = s.carried;
      j["visible_after"] = s.visible_fraction;
      j["entropy"] = s.entropy;
      j["candidates"] = s.candidates;
      j["score"] = f.score;
    } else if (i + 1 < r.frames.size()) {
      // the decision that found no push (termination no_action)
      j["kind"] = "no_action";
      j["score"] = f.score;
    } else {
      j["kind"] = "final";
    }
    frames.push_back(j);
  }
  return Json{{"policy", rec.policy},
              {"occluders", rec.occluders},
              {"scene", rec.scene},
              {"scene_seed", std::to_string(rec.scene_seed)},
              {"success", rec.success},
              {"steps", rec.steps},
              {"termination", rec.termination},
              {"final_visible_fraction", rec.final_visible_fraction},
              {"trace_hash", rec.trace_hash},
              {"image", image},
              {"frames", frames}};
}

ReportSummary write_report(const Json& result, const std::string& source,
                           const std::string& out_dir, const ReportOptions& options) {
  const auto t_start = Clock::now();
  // everything is validated before anything is written
  const BenchConfig cfg = load_bench_config(result, source);
  const std::vector<RolloutRecord> records = bench_rollouts_from_result(result, source);
  if (records.empty()) throw Error(source + ": no rollouts to report");
  check_protocol_size(cfg, records.size(), source);
  const std::vector<BenchTask> tasks = bench_tasks(cfg);
  const std::vector<size_t> task_of = match_records_to_tasks(cfg, tasks, records, source);
  check_report_dir(out_dir);
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();

  const ReportScenes scenes = build_report_scenes(cfg, tasks, task_of, threads);
  std::shared_ptr<const FcnModel> fcn_model;
  if (cfg.perception == "fcn") fcn_model = load_fcn_model(cfg.fcn_model);

  // the temporary folder beside out_dir, removed on any error
  TempDir tmp;
  prepare_temp_dir(tmp, out_dir, cfg.policies);

  // re-run every rollout with its frames; check its hash; write its filmstrip
  const RerunContext ctx{result,  source, cfg,       records,  tasks,
                         task_of, scenes, fcn_model, tmp.path, options};
  const Reruns reruns = rerun_rollouts(ctx, threads);
  write_page_files(tmp.path, report_data_json(ctx, reruns));

  ReportSummary s;
  s.rollouts = static_cast<long>(records.size());
  for (long f : reruns.frame_counts) s.frames += f;
  s.bytes = folder_bytes(tmp.path);
  move_into_place(tmp.path, out_dir);
  tmp.keep = true;
  s.seconds = seconds_since(t_start);
  return s;
}

}  // namespace laxray
