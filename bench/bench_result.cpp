#include "laxray/bench/bench_result.hpp"

#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"

namespace laxray {

Json bench_result_json(const BenchConfig& c, const std::vector<RolloutRecord>& rollouts,
                       const Json& timing, bool complete) {
  const BenchSummary s = summarize_rollouts(c.policies, c.occluders, rollouts);
  Json rs = Json::array();
  for (const RolloutRecord& r : rollouts) rs.push_back(rollout_record_to_json(r));
  return Json{{"format", kBenchFormat}, {"complete", complete}, {"config", bench_config_to_json(c)},
              {"cells", s.cells},       {"average", s.average}, {"paired", s.paired},
              {"rollouts", rs},         {"timing", timing}};
}

Json bench_result_json(const BenchResult& r) {
  return bench_result_json(r.config, r.rollouts, r.timing, true);
}

BenchConfig bench_config_from_result(const Json& result, const std::string& src) {
  if (!result.is_object() || result.value("format", Json()) != kBenchFormat)
    throw Error(src + ": not a bench result (format " + kBenchFormat + ")");
  // the fields compare, merge and the report read besides the config and the rollouts
  if (result.contains("complete") && !result["complete"].is_boolean())
    throw Error(src + ".complete must be true or false");
  if (result.contains("timing") && !result["timing"].is_object())
    throw Error(src + ".timing must be a JSON object");
  const Json& config = require_key(result, "config", src);
  if (config.is_object() && config.contains("version") && !config["version"].is_string())
    throw Error(src + ".config.version must be a string");
  BenchConfig c;
  apply_bench_config_json(c, config, src + ".config");
  finalize_bench_config(c);
  return c;
}

std::vector<RolloutRecord> bench_rollouts_from_result(const Json& result, const std::string& src) {
  const Json& rs = require_key(result, "rollouts", src);
  if (!rs.is_array()) throw Error(src + ".rollouts must be an array");
  std::vector<RolloutRecord> out;
  for (size_t i = 0; i < rs.size(); ++i)
    out.push_back(rollout_record_from_json(rs[i], src + ".rollouts[" + std::to_string(i) + "]"));
  return out;
}

Json merge_bench_results(const std::vector<Json>& parts, const std::vector<std::string>& sources) {
  if (parts.empty()) throw Error("merge: no inputs");
  auto unsharded = [](const Json& result, const std::string& src) {
    Json c = require_key(result, "config", src);
    c.erase("shard");
    return c;
  };
  BenchConfig cfg = bench_config_from_result(parts[0], sources[0]);
  const Json first = unsharded(parts[0], sources[0]);
  for (size_t i = 1; i < parts.size(); ++i) {
    bench_config_from_result(parts[i], sources[i]);
    const Json other = unsharded(parts[i], sources[i]);
    if (other == first) continue;
    std::string key = Json::diff(first, other).at(0).at("path").get<std::string>();
    std::replace(key.begin(), key.end(), '/', '.');  // "/generator/min_gap" -> ".generator.min_gap"
    throw Error("merge: " + sources[i] + " was run with another configuration than " + sources[0] +
                " (config" + key + " differs)");
  }
  cfg.shard_index = 0;
  cfg.shard_count = 1;
  size_t held = 0;
  for (size_t i = 0; i < parts.size(); ++i)
    if (parts[i].is_object() && parts[i].contains("rollouts") && parts[i]["rollouts"].is_array())
      held += parts[i]["rollouts"].size();
  check_protocol_size(cfg, held, "merge: " + sources[0]);
  const std::vector<BenchTask> tasks = bench_tasks(cfg);
  const std::map<BenchTaskKey, size_t> index = bench_task_index(cfg, tasks);
  std::vector<RolloutRecord> records(tasks.size());
  std::vector<int> from(tasks.size(), -1);
  Json shards = Json::array();
  double wall_sum = 0, wall_max = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    // a checkpoint of a shard that was stopped is finished first, not merged
    if (parts[i].is_object() && parts[i].contains("complete") && parts[i]["complete"] == false)
      throw Error("merge: " + sources[i] +
                  " is an unfinished checkpoint (complete: false); finish it with laxray bench "
                  "--resume -o " +
                  sources[i]);
    for (const RolloutRecord& r : bench_rollouts_from_result(parts[i], sources[i])) {
      const BenchTaskKey key{r.policy, r.occluders, r.scene};
      auto it = index.find(key);
      if (it == index.end())
        throw Error("merge: " + sources[i] + ": " + describe_rollout(key) +
                    " is not part of the protocol");
      if (from[it->second] >= 0)
        throw Error("merge: duplicate " + describe_rollout(key) + " in " +
                    sources[static_cast<size_t>(from[it->second])] + " and " + sources[i]);
      if (r.scene_seed != tasks[it->second].scene_seed)
        throw Error("merge: " + sources[i] + ": " + describe_rollout(key) +
                    " has another scene seed");
      records[it->second] = r;
      from[it->second] = static_cast<int>(i);
    }
    const Json t = parts[i].value("timing", Json::object());
    const double w = get_number_or(t, "wall_seconds", sources[i] + ".timing", 0.0);
    wall_sum += w;
    wall_max = std::max(wall_max, w);
    shards.push_back(Json{{"source", recorded_path(sources[i])},
                          {"shard", parts[i].at("config").value("shard", Json())},
                          {"timing", t}});
  }
  long missing = 0;
  std::string example;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (from[i] < 0) {
      if (missing++ == 0)
        example = describe_rollout({cfg.policies[tasks[i].policy],
                                    cfg.occluders[static_cast<size_t>(tasks[i].occluders_index)],
                                    tasks[i].scene});
    }
  if (missing > 0)
    throw Error("merge: " + std::to_string(missing) + " of " + std::to_string(tasks.size()) +
                " rollouts are missing, e.g. " + example +
                " (is every shard there, and complete?)");
  const Json timing{{"merged_from", parts.size()},
                    {"wall_seconds_sum", wall_sum},
                    {"wall_seconds_max", wall_max},
                    {"shards", shards}};
  return bench_result_json(cfg, records, timing, true);
}

void check_output_path(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  // a FIFO or device (/dev/stdout) is written through: it only has to be writable itself
  if (is_write_through(path) && !fs::is_directory(p, ec)) {
    if (::access(path.c_str(), W_OK) != 0) throw Error(option + " " + path + " is not writable");
    return;
  }
  if (!fs::is_directory(dir, ec))
    throw Error(option + " " + path + ": folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(option + " " + path + ": folder " + dir.string() + " is not writable");
  if (fs::is_directory(p, ec)) throw Error(option + " " + path + " is a folder");
}

std::string write_bench_files(const Json& result, const std::string& out,
                              const std::string& markdown) {
  const std::string md = bench_markdown(result);
  if (!out.empty()) write_file_atomic(out, result.dump(2) + "\n");
  if (!markdown.empty()) write_file_atomic(markdown, md);
  return md;
}

}  // namespace laxray
