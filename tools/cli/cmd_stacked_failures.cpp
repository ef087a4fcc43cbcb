// laxray stacked-failures: for each failed rollout of a stacked policy in a bench result, the
// policy's candidate set at t = 0 (from the observation alone: the pushes, the pick-and-places
// and why every other move was refused) and the optimum's first action on the same scene, with
// whether the candidate set holds it or an equivalent and, if not, which of the policy's checks
// removes it. A diagnostic: it reads the true state (the optimum) here in the harness, never
// inside a policy. scripts/stacked_failures classifies the rollouts' traces and tabulates this.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/pick_place_candidates.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/stacked_pushes.hpp"
#include "laxray/privileged/optimal.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

namespace {

const PickPlaceOptions& pick_place_options_of(const PolicyOptions& o, const std::string& policy) {
  return policy == "mctsss" ? o.mctsss.pick_place : o.darss.pick_place;
}
const StackedPushOptions& push_options_of(const PolicyOptions& o, const std::string& policy) {
  return policy == "mctsss" ? o.mctsss.pushes : o.darss.pushes;
}

Json push_json(const PushAction& p) {
  return Json{{"label", p.label}, {"side", p.side}, {"distance", p.distance}};
}

// the optimum's first action against the policy's t = 0 candidates: "contained" (the same
// object pushed the same way, or picked onto the same support: any floor spot counts for a
// destack) or the reason the candidates lack it
Json judge_first(const OptimalPush& first, const std::vector<PushAction>& pushes,
                 const std::vector<PickPlaceCandidate>& places, const Observation& obs,
                 const SceneEstimate& est, const PickPlaceOptions& pp) {
  Json j;
  if (first.kind == ActionKind::kPush) {
    const PushAction& a = first.action;
    j = {{"kind", "push"}, {"source", first.source}, {"label", a.label}, {"distance", a.distance}};
    bool any = false, same_way = false;
    double best = 0;
    for (const PushAction& p : pushes) {
      if (p.label != a.label) continue;
      any = true;
      if (p.distance * a.distance > 0) {
        same_way = true;
        best = std::max(best, std::fabs(p.distance));
      }
    }
    if (!est.find(a.label))
      j["verdict"] = "object_not_seen";
    else if (same_way)
      j["verdict"] = std::fabs(a.distance) > best + 0.01 ? "contained_shorter" : "contained";
    else
      j["verdict"] = any ? "push_other_way_only" : "no_push_of_object";
    j["candidate_distance"] = best;
    return j;
  }
  const PickPlaceAction& a = first.pick_place;
  j = {{"kind", "pick_place"}, {"source", first.source},
       {"label", a.label},     {"onto", a.onto},
       {"dx", a.dx},           {"dz", a.dz}};
  bool same = false;
  for (const PickPlaceCandidate& c : places)
    same = same || (c.action.label == a.label && c.action.onto == a.onto);
  // the policy's checks on the optimum's own move (its translation applied to the estimate)
  const PlaceCheck exact = check_pick_place(obs, est, pp, a);
  j["exact_check"] = place_check_name(exact);
  j["verdict"] = same ? "contained" : std::string("removed_") + place_check_name(exact);
  return j;
}

}  // namespace

Run add_stacked_failures_command(CLI::App& app) {
  struct Options {
    std::string result, out;
    std::vector<std::string> policies = {"darss", "mctsss"};
    bool optimum = true;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "stacked-failures",
      "diagnostic: the t = 0 candidates of each failed stacked rollout of a bench result, "
      "against the optimum's first action");
  sub->add_option("result", opt->result, "bench result JSON (laxray bench -o)")->required();
  sub->add_option("--policies", opt->policies, "policies whose failures are examined")
      ->delimiter(',');
  sub->add_option("--optimum", opt->optimum, "plan the optimum on each failed scene (true)");
  sub->add_option("-o,--out", opt->out, "output JSON")->required();
  return [opt] {
    const Json file = read_json_file(opt->result);
    if (!file.is_object() || !file.contains("config") || !file.contains("rollouts"))
      throw Error(opt->result + ": not a bench result (needs \"config\" and \"rollouts\")");
    BenchConfig cfg;
    apply_bench_config_json(cfg, file["config"], opt->result + ".config");
    finalize_bench_config(cfg);
    const PolicyOptions po = bench_policy_options(cfg);
    const std::set<std::string> wanted(opt->policies.begin(), opt->policies.end());
    std::map<std::pair<int, int>, OptimalResult> optimum_of;  // (occluders, scene) -> its plan
    Json rows = Json::array();
    for (const Json& r : file["rollouts"]) {
      const std::string policy = r.at("policy").get<std::string>();
      if (!wanted.count(policy) || r.at("success").get<bool>()) continue;
      const int occ = r.at("occluders").get<int>(), k = r.at("scene").get<int>();
      const uint64_t seed = bench_scene_seed(cfg.seed, occ, k);
      const Scene scene = generate_bench_scene(cfg, occ, seed);
      Env env;
      env.reset(scene, 0);
      const Observation obs = env.observe();
      const SceneEstimate est = estimate_objects(obs);
      const PickPlaceOptions& pp = pick_place_options_of(po, policy);
      std::vector<PlaceRejection> rejected;
      const std::vector<PickPlaceCandidate> places = pick_place_candidates(obs, est, pp, &rejected);
      const std::vector<PushAction> pushes =
          stacked_candidate_pushes(obs, est, po.candidates, push_options_of(po, policy));
      Json row = {{"policy", policy},
                  {"occluders", occ},
                  {"scene", k},
                  {"termination", r.at("termination")},
                  {"steps", r.at("steps")},
                  {"objects_seen", est.objects.size()},
                  {"pushes", pushes.size()},
                  {"pick_places", places.size()}};
      std::map<std::string, int> why;
      for (const PlaceRejection& x : rejected) ++why[place_check_name(x.why)];
      row["refused_pick_places"] = why;
      Json ps = Json::array();
      for (const PushAction& p : pushes) ps.push_back(push_json(p));
      row["push_candidates"] = ps;
      if (opt->optimum) {
        auto it = optimum_of.find({occ, k});
        if (it == optimum_of.end())
          it = optimum_of
                   .emplace(std::make_pair(occ, k),
                            plan_optimal(scene, cfg.max_actions, cfg.reveal, optimal_options(cfg)))
                   .first;
        const OptimalResult& o = it->second;
        Json oj = {{"status", optimal_status_name(o.status)}, {"plan_length", o.plan.size()}};
        if (!o.plan.empty()) oj["first"] = judge_first(o.plan[0], pushes, places, obs, est, pp);
        row["optimum"] = oj;
      }
      rows.push_back(row);
      std::fprintf(stderr, "%s %d/%d: %zu pushes, %zu pick-places\n", policy.c_str(), occ, k,
                   pushes.size(), places.size());
    }
    write_file_atomic(opt->out, Json{{"source", opt->result}, {"rows", rows}}.dump(1) + "\n");
  };
}

}  // namespace laxray::cli
