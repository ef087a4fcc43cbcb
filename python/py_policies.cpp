// Perceptions (the oracle, the FCN), the built-in policies (each with its own memory), candidate
// pushes, and decide_batch: many C++ policies deciding in parallel without the GIL.
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <set>

#include "bindings.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/pick_place_candidates.hpp"
#include "laxray/policies/policy.hpp"
#include "py_args.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// The perceptions that serve a policy: an oracle keeps per-search state (its last real
// observation), so one perception serves one policy.
std::mutex perceptions_mutex;
std::set<const Perception*> perceptions_in_use;

// a built-in policy with its perception (the policy owns its memory; reset() starts a new
// search); the episode and step of the last observation it decided on catch a new episode
// without reset()
struct PyPolicy {
  std::shared_ptr<Perception> perception;
  std::unique_ptr<Policy> policy;
  uint64_t episode = 0;
  int last_step = -1;

  ~PyPolicy() {
    std::lock_guard<std::mutex> lock(perceptions_mutex);
    if (perception) perceptions_in_use.erase(perception.get());
  }
  void reset() {
    policy->reset();
    episode = 0;
    last_step = -1;
  }
  // refuses an observation of another episode, or of a step already decided
  void check(const Observation& obs, const std::string& who) const {
    if (obs.episode == 0) return;  // not from the simulator (a real camera): not checked
    if (episode != 0 && obs.episode != episode)
      throw Error(who + ": the observation is from a new episode; call reset() first (a " +
                  "policy's memory is one search)");
    if (episode == obs.episode && obs.step <= last_step)
      throw Error(who + ": already decided at step " + std::to_string(last_step) +
                  " of this episode (one decision per step; reset() starts over)");
  }
  void decided(const Observation& obs) {
    if (obs.episode == 0) return;
    episode = obs.episode;
    last_step = obs.step;
  }
};

std::unique_ptr<PyPolicy> new_policy(const std::string& name, std::shared_ptr<Perception> given,
                                     const py::kwargs& kw) {
  auto p = std::make_unique<PyPolicy>();
  const std::string canonical = canonical_policy_name(name, 1);
  // keyword options through the policy's tables (its own sections, then candidates)
  PolicyOptions options;
  for (auto item : kw) {
    const std::string key = item.first.cast<std::string>();
    const std::string who = "Policy " + canonical + ": " + key;
    const OptionSpec& spec = policy_option_spec(canonical, key, "Policy " + canonical);
    set_policy_option(canonical, options, key, option_arg(spec, item.second, who),
                      "Policy " + canonical);
  }
  std::shared_ptr<Perception> perception = given ? given : std::make_shared<OraclePerception>();
  p->policy = make_policy(canonical, *perception, options);
  std::lock_guard<std::mutex> lock(perceptions_mutex);
  if (!perceptions_in_use.insert(perception.get()).second)
    throw Error(
        "Policy: this perception already serves another policy; make one perception "
        "per policy (it keeps per-search state)");
  p->perception = std::move(perception);
  return p;
}

const Observation& observation_arg(py::handle o, const std::string& who) {
  if (!py::isinstance<Observation>(o))
    throw py::type_error(who + ": observation must be a laxray.Observation");
  const Observation& obs = o.cast<const Observation&>();
  try {
    validate_observation(obs);
  } catch (const Error& e) {
    throw Error(who + ": " + e.what());
  }
  return obs;
}

std::shared_ptr<Perception> make_perception(const std::string& kind, const std::string& model) {
  if (kind == "oracle") return std::make_shared<OraclePerception>();
  if (kind == "fcn") return std::make_shared<FcnPerception>(load_fcn_model(model));
  throw Error("unknown perception \"" + kind + "\" (oracle, fcn)");
}

// one silhouette cache per camera / shelf / target set-up, shared read-only by the oracle
// perceptions made for an env's scene (as the bench shares them)
std::shared_ptr<Perception> oracle_for(const Env& env) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  const PoseGrid grid;
  std::lock_guard<std::mutex> lock(mutex);
  const size_t c = bench_silhouette_cache(caches, env_scene(env), grid);
  return std::make_shared<OraclePerception>(grid, OccupancyOptions{}, caches[c]);
}

// a pick-and-place outcome's name back to its value
PickPlaceResult::Outcome parse_outcome(const std::string& name, const std::string& at) {
  using O = PickPlaceResult::Outcome;
  for (O o : {O::kPlaced, O::kCovered, O::kUnseen, O::kBlocked, O::kMissed})
    if (name == pick_place_outcome_name(o)) return o;
  throw Error(at + " must be placed, covered, unseen, blocked or missed (got \"" + name + "\")");
}

py::dict decision_dict(const Decision& d) {
  py::dict r;
  r["has_action"] = d.has_action;
  // a PushAction, or a PickPlaceAction when the policy chose the suction tool
  r["action"] = !d.has_action                      ? py::none()
                : d.kind == ActionKind::kPickPlace ? py::cast(d.pick_place)
                                                   : py::cast(d.action);
  r["candidates"] = d.candidates;
  r["score"] = d.score;
  r["entropy"] = d.entropy;
  r["consistent_poses"] = d.consistent_poses;
  r["p1d"] = d.p1d;
  return r;
}

void bind_perception(py::module_& m) {
  py::class_<Occupancy>(m, "Occupancy", "where the hidden target can be (paper P_t)")
      .def_readonly("p1d", &Occupancy::p1d, "the 1D distribution over image columns")
      .def_readonly("consistent_poses", &Occupancy::consistent_poses,
                    "target poses consistent with the observation (-1: not a pose model)");
  py::class_<Perception, std::shared_ptr<Perception>>(
      m, "Perception", "an occupancy distribution from observations (the oracle or the FCN)")
      .def_property_readonly("name", &Perception::name, "\"oracle\" or \"fcn\"")
      .def(
          "predict",
          [](Perception& p, py::object o) {
            const Observation& obs = observation_arg(o, "Perception.predict");
            InUse use({&p}, "this perception");
            py::gil_scoped_release release;
            return p.predict(obs);
          },
          py::arg("observation"), "the occupancy distribution of one observation");
  m.def(
      "OraclePerception",
      [](const Env* env) {
        if (env && !env->ready())
          throw Error("OraclePerception: env has not been reset (call env.reset(...) first)");
        return env ? oracle_for(*env) : make_perception("oracle", "");
      },
      py::arg("env") = nullptr,
      "the exact occupancy oracle over the 17x22x8 pose grid; with `env` (reset), its silhouette "
      "cache is shared with every oracle made for the same set-up");
  m.def(
      "FcnPerception",
      [](py::object model) {
        return make_perception("fcn", str_arg(model, "FcnPerception: model"));
      },
      py::arg("model"), "the learned perception (an ONNX model file, its card beside it)");
}

// the pick-and-place candidates' options from keywords, through their table
PickPlaceOptions pick_place_options(const py::kwargs& kw, const std::string& who) {
  PickPlaceOptions options;
  apply_options_dict(pick_place_option_table(), options, kw, who, who);
  return options;
}

// the actions of an observation's candidate pick-and-places, in the generator's order
std::vector<PickPlaceAction> pick_place_actions(const Observation& obs,
                                                const PickPlaceOptions& options) {
  std::vector<PickPlaceAction> out;
  for (const PickPlaceCandidate& c : pick_place_candidates(obs, estimate_objects(obs), options))
    out.push_back(c.action);
  return out;
}

// The envs' batched candidates: each observation's (None: none), in parallel without the GIL;
// each list depends on its observation alone, so it is the same for any thread count
std::vector<std::vector<PickPlaceAction>> pick_place_batch(py::list observations,
                                                           py::object threads,
                                                           const py::kwargs& kw) {
  const std::string who = "pick_place_candidates";
  const int t = int_arg(threads, who + ": threads", 0, 1 << 12);
  const PickPlaceOptions options = pick_place_options(kw, who);
  std::vector<const Observation*> obs;
  for (size_t k = 0; k < observations.size(); ++k)
    obs.push_back(
        observations[k].is_none()
            ? nullptr
            : &observation_arg(observations[k], who + ": observations[" + std::to_string(k) + "]"));
  before_threads(t, who);
  std::vector<std::vector<PickPlaceAction>> out(obs.size());
  std::vector<std::string> errors(obs.size());
  {
    py::gil_scoped_release release;
    const int threads_used = t > 0 ? t : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_used)
    for (long i = 0; i < static_cast<long>(obs.size()); ++i) {
      const size_t k = static_cast<size_t>(i);
      try {
        if (obs[k]) out[k] = pick_place_actions(*obs[k], options);
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  }
  for (size_t k = 0; k < errors.size(); ++k)
    if (!errors[k].empty())
      throw Error(who + ": observations[" + std::to_string(k) + "]: " + errors[k]);
  return out;
}

// the most candidate pick-and-places `occluders` seen objects can have: each to every floor spot
// and, restacking, onto every other object's top (the envs' action space block)
int pick_place_slots(py::object occluders, const py::kwargs& kw) {
  const int n = int_arg(occluders, "pick_place_slots: occluders", 0, 1 << 12);
  const PickPlaceOptions o = pick_place_options(kw, "pick_place_candidates");
  return n * (o.floor_x * o.floor_z + (o.restack && n > 0 ? n - 1 : 0));
}

// every policy on its observation, in parallel without the GIL; every input is checked
// before any policy decides, and a policy may appear once
py::tuple decide_batch(std::vector<PyPolicy*> policies, py::list observations, py::object active,
                       py::object threads) {
  const size_t n = policies.size();
  const int t = int_arg(threads, "decide_batch: threads", 0, 1 << 12);
  before_threads(t, "decide_batch");
  if (observations.size() != n)
    throw Error("decide_batch: one observation per policy (" + std::to_string(n) + " policies, " +
                std::to_string(observations.size()) + " observations)");
  const std::vector<uint8_t> act =
      active.is_none() ? std::vector<uint8_t>(n, 1) : mask_array(active, n, "decide_batch: active");
  // every input checked before any policy decides
  std::vector<const Observation*> obs(n, nullptr);
  std::vector<const void*> claimed;
  for (size_t k = 0; k < n; ++k) {
    if (!policies[k])
      throw py::type_error("decide_batch: policies[" + std::to_string(k) + "] is None");
    claimed.push_back(policies[k]);
    claimed.push_back(policies[k]->perception.get());
    if (!act[k]) continue;
    const std::string who = "decide_batch: observations[" + std::to_string(k) + "]";
    obs[k] = &observation_arg(observations[k], who);
    policies[k]->check(*obs[k], who);
  }
  std::set<const void*> seen;
  for (size_t k = 0; k < n; ++k)
    if (!seen.insert(policies[k]).second)
      throw Error("decide_batch: policies[" + std::to_string(k) +
                  "] appears twice (a policy's memory is one search: one per env)");
  InUse use(claimed, "a policy of this batch");
  std::vector<Decision> decisions(n);
  py::array_t<uint8_t> has(static_cast<py::ssize_t>(n));
  uint8_t* h = has.mutable_data();
  std::vector<std::string> errors(n);
  {
    py::gil_scoped_release release;
    const int threads_used = t > 0 ? t : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_used)
    for (long i = 0; i < static_cast<long>(n); ++i) {
      const size_t k = static_cast<size_t>(i);
      h[k] = 0;
      if (!act[k]) continue;
      try {
        decisions[k] = policies[k]->policy->decide(*obs[k]);
        h[k] = decisions[k].has_action;
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  }
  for (size_t k = 0; k < n; ++k)
    if (act[k] && errors[k].empty()) policies[k]->decided(*obs[k]);
  for (size_t k = 0; k < n; ++k)
    if (!errors[k].empty()) throw Error("policy " + std::to_string(k) + ": " + errors[k]);
  // each env's action: a PushAction, or a PickPlaceAction where the policy chose the suction
  // tool (BatchEnv.step takes both)
  py::list actions;
  for (const Decision& d : decisions)
    actions.append(d.has_action && d.kind == ActionKind::kPickPlace ? py::cast(d.pick_place)
                                                                    : py::cast(d.action));
  return py::make_tuple(actions, has);
}

void bind_policy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy",
                       "a built-in policy (laxray.policies() lists them) with its "
                       "perception and its memory of one search. Call reset() between "
                       "episodes; one thread at a time; one perception per policy.")
      .def(py::init([](py::object name, std::shared_ptr<Perception> perception,
                       const py::kwargs& options) {
             return new_policy(str_arg(name, "Policy: name"), std::move(perception), options);
           }),
           py::arg("name"), py::arg("perception") = nullptr,
           "name: a policy of laxray.policies(); perception: None (the exact oracle) or a "
           "perception no other policy uses; keywords: the policy's options (docs/options.md: "
           "its own section's keys and the candidates', e.g. Policy(\"belief\", samples=16))")
      .def_property_readonly(
          "name", [](const PyPolicy& p) { return p.policy->name(); }, "the canonical name")
      .def("reset", &PyPolicy::reset, "forget the search so far (a new episode)")
      .def(
          "decide",
          [](PyPolicy& p, py::object o) {
            const Observation& obs = observation_arg(o, "Policy.decide");
            p.check(obs, "Policy.decide");
            InUse use({&p, p.perception.get()}, "this policy");
            Decision d;
            {
              py::gil_scoped_release release;
              d = p.policy->decide(obs);
            }
            p.decided(obs);
            return decision_dict(d);
          },
          py::arg("observation"),
          "one push from one observation: {has_action, action (PushAction or None), "
          "candidates, score, entropy, consistent_poses, p1d}; the memory is updated");

  m.def("decide_batch", &decide_batch, py::arg("policies"), py::arg("observations"),
        py::arg("active") = py::none(), py::arg("threads") = 0,
        "every policy decides on its observation (None where inactive), in parallel without "
        "the GIL; returns (actions, has_action uint8 array): each a PushAction, or a "
        "PickPlaceAction where a stacked policy chose the suction tool. Each policy at most "
        "once.");
}

// the bench's trace hash of a rollout driven from Python (Env, ShelfEnv, VectorShelfEnv)
std::string python_trace_hash(py::object policy, py::object initial, py::object final_visible,
                              py::object termination, py::list steps) {
  RolloutResult r;
  r.policy = str_arg(policy, "trace_hash: policy");
  r.initial_visible_fraction = real_arg(initial, "trace_hash: initial_visible_fraction");
  r.final_visible_fraction = real_arg(final_visible, "trace_hash: final_visible_fraction");
  r.termination = str_arg(termination, "trace_hash: termination");
  if (r.termination != "revealed" && r.termination != "budget" && r.termination != "no_action")
    throw Error("trace_hash: termination must be revealed, budget or no_action");
  r.success = r.termination == "revealed";
  for (size_t k = 0; k < steps.size(); ++k) {
    const std::string at = "trace_hash: steps[" + std::to_string(k) + "]";
    const py::tuple pair = steps[k].cast<py::tuple>();
    if (pair.size() != 2) throw Error(at + " must be a (decision, step) pair");
    const py::dict d = pair[0].cast<py::dict>(), e = pair[1].cast<py::dict>();
    StepRecord s;
    const py::object action = d["action"];
    if (py::isinstance<PickPlaceAction>(action)) {
      // a pick-and-place's record: its outcome and support from the step dict
      s.kind = ActionKind::kPickPlace;
      s.pick_place = action.cast<PickPlaceAction>();
      s.outcome = parse_outcome(str_arg(e["outcome"], at + ".outcome"), at + ".outcome");
      s.support = int_arg(e["support"], at + ".support");
    } else {
      s.action = action.cast<PushAction>();
      s.actual_distance = real_arg(e["actual_distance"], at + ".actual_distance");
    }
    s.entropy = real_arg(d["entropy"], at + ".entropy");
    s.candidates = int_arg(d["candidates"], at + ".candidates");
    s.object = int_arg(e["object"], at + ".object");
    s.carried = int_arg(e["carried"], at + ".carried");
    s.visible_fraction = real_arg(e["visible_fraction"], at + ".visible_fraction");
    r.steps.push_back(s);
  }
  return trace_hash(r);
}

}  // namespace

void py_bind_policies(py::module_& m) {
  bind_perception(m);
  bind_policy(m);
  m.def(
      "candidate_pushes",
      [](py::object o) {
        const Observation& obs = observation_arg(o, "candidate_pushes");
        return candidate_pushes(obs, estimate_objects(obs));
      },
      py::arg("observation"),
      "the candidate pushes of an observation (blade slots, free run), ordered by label, then "
      "left blade before right");
  m.def(
      "pick_place_candidates",
      [](py::object o, const py::kwargs& kw) {
        const Observation& obs = observation_arg(o, "pick_place_candidates");
        const PickPlaceOptions options = pick_place_options(kw, "pick_place_candidates");
        py::gil_scoped_release release;
        return pick_place_actions(obs, options);
      },
      py::arg("observation"),
      "the candidate pick-and-places of an observation (the stacked policies' generator, "
      "docs/stacked.md: objects with nothing seen on them, to floor spots then onto other "
      "objects' tops, each landing on the estimates and swept through seen-free space), ordered "
      "by picked label; keywords: the pick_place options (floor_x, floor_z, restack, place_margin, "
      "rest_tolerance; docs/options.md)");
  // for the gymnasium envs (python/laxray/envs.py), not the public API
  m.def("_pick_place_candidates_batch", &pick_place_batch, py::arg("observations"),
        py::arg("threads") = 0,
        "each observation's pick_place_candidates (None: none), in parallel; keywords: the "
        "options");
  m.def("_pick_place_slots", &pick_place_slots, py::arg("occluders"),
        "the most candidate pick-and-places of `occluders` seen objects; keywords: the options");
  m.def(
      "scene_seed",
      [](py::object seed, py::object occluders, py::object scene) {
        const auto [lo, hi] = occluder_bounds();
        return bench_scene_seed(seed_arg(seed, "scene_seed: seed"),
                                int_arg(occluders, "scene_seed: occluders", lo, hi),
                                int_arg(scene, "scene_seed: scene", 0, INT32_MAX));
      },
      py::arg("seed"), py::arg("occluders"), py::arg("scene"),
      "the bench's seed of scene `scene` with `occluders` occluders for base seed `seed`");
  m.def("trace_hash", &python_trace_hash, py::arg("policy"), py::arg("initial_visible_fraction"),
        py::arg("final_visible_fraction"), py::arg("termination"), py::arg("steps"),
        "the bench's trace hash (16 hex digits) of a rollout driven from Python: steps is a list "
        "of (decision dict of Policy.decide, step dict of Env.step); termination revealed, "
        "budget or no_action");
  m.def(
      "policies", [] { return policy_names(); },
      "the policy names bench accepts (built-in, then registered; derN for any N in [1, 10]); "
      "Policy accepts every one but \"optimal\" (the bench's search on the true state)");
  m.def(
      "policy_info",
      [] {
        py::list out;
        for (const PolicyInfo& p : built_in_policies()) {
          py::dict d;
          d["name"] = p.name == "der" ? std::string("derN") : p.name;
          d["summary"] = p.summary;
          d["sections"] = p.sections;
          d["bench_only"] = p.privileged;
          out.append(d);
        }
        return out;
      },
      "the built-in policies' registry: name, summary, option sections, bench_only");
}

}  // namespace laxray
