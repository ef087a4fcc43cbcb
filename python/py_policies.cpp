// Perceptions (the oracle, the FCN), the built-in policies (each with its own memory), candidate
// pushes, and decide_batch: many C++ policies deciding in parallel without the GIL.
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "base/error.hpp"
#include "bench/bench.hpp"
#include "bindings.hpp"
#include "engine/env.hpp"
#include "policies/candidates.hpp"
#include "policies/fcn_perception.hpp"
#include "policies/objects.hpp"
#include "policies/perception.hpp"
#include "policies/policy.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// a built-in policy with its perception and its memory (reset() starts a new search)
struct PyPolicy {
  std::shared_ptr<Perception> perception;
  std::unique_ptr<Policy> policy;
  PolicyMemory memory;
};

std::shared_ptr<Perception> make_perception(const std::string& kind, const std::string& model) {
  if (kind == "oracle") return std::make_shared<OraclePerception>();
  if (kind == "fcn")
    return std::make_shared<FcnPerception>(std::make_shared<const FcnModel>(model));
  throw Error("unknown perception \"" + kind + "\" (oracle, fcn)");
}

// one silhouette cache per camera / shelf / target set-up, shared read-only by the oracle
// perceptions made for an env's scene (as the bench shares them)
std::shared_ptr<Perception> oracle_for(const Env& env) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  const PoseGrid grid;
  std::lock_guard<std::mutex> lock(mutex);
  const size_t c = bench_silhouette_cache(caches, env.scene(), grid);
  return std::make_shared<OraclePerception>(grid, OccupancyOptions{}, caches[c]);
}

py::dict decision_dict(const Decision& d) {
  py::dict r;
  r["has_action"] = d.has_action;
  r["action"] = d.has_action ? py::cast(d.action) : py::none();
  r["candidates"] = d.candidates;
  r["score"] = d.score;
  r["entropy"] = d.entropy;
  r["consistent_poses"] = d.consistent_poses;
  r["p1d"] = d.p1d;
  return r;
}

void bind_perception(py::module_& m) {
  py::class_<Occupancy>(m, "Occupancy")
      .def_readonly("p1d", &Occupancy::p1d, "the 1D distribution over image columns")
      .def_readonly("consistent_poses", &Occupancy::consistent_poses);
  py::class_<Perception, std::shared_ptr<Perception>>(m, "Perception")
      .def_property_readonly("name", &Perception::name)
      .def(
          "predict", [](Perception& p, const Observation& o) { return p.predict(o); },
          py::call_guard<py::gil_scoped_release>(), py::arg("observation"));
  m.def(
      "OraclePerception",
      [](const Env* env) { return env ? oracle_for(*env) : make_perception("oracle", ""); },
      py::arg("env") = nullptr,
      "the exact occupancy oracle over the 17x22x8 pose grid; with `env` (reset), its silhouette "
      "cache is shared with every oracle made for the same set-up");
  m.def(
      "FcnPerception", [](const std::string& model) { return make_perception("fcn", model); },
      py::arg("model") = "models/fcn.onnx", "the learned perception (ONNX model, card beside it)");
}

void bind_policy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy", "a built-in policy (scan, gupta, mdar, dar, derN)")
      .def(py::init([](const std::string& name, std::shared_ptr<Perception> perception) {
             auto p = std::make_unique<PyPolicy>();
             p->perception = perception ? perception : make_perception("oracle", "");
             p->policy = make_policy(canonical_policy_name(name, 1), *p->perception);
             return p;
           }),
           py::arg("name"), py::arg("perception") = nullptr)
      .def_property_readonly("name", [](const PyPolicy& p) { return p.policy->name(); })
      .def(
          "reset", [](PyPolicy& p) { p.memory = PolicyMemory{}; }, "forget the search so far")
      .def(
          "decide",
          [](PyPolicy& p, const Observation& obs) {
            Decision d;
            {
              py::gil_scoped_release release;
              d = p.policy->decide(obs, p.memory);
            }
            return decision_dict(d);
          },
          py::arg("observation"));

  m.def(
      "decide_batch",
      [](std::vector<PyPolicy*> policies, std::vector<const Observation*> obs, py::object active,
         int threads) {
        const size_t n = policies.size();
        if (obs.size() != n) throw Error("decide_batch: one observation per policy");
        std::vector<uint8_t> act(n, 1);
        if (!active.is_none()) act = active.cast<std::vector<uint8_t>>();
        if (act.size() != n) throw Error("decide_batch: active must have one entry per policy");
        std::vector<PushAction> pushes(n);
        py::array_t<uint8_t> has(static_cast<py::ssize_t>(n));
        uint8_t* h = has.mutable_data();
        std::vector<std::string> errors(n);
        {
          py::gil_scoped_release release;
          const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(t)
          for (long i = 0; i < static_cast<long>(n); ++i) {
            const size_t k = static_cast<size_t>(i);
            h[k] = 0;
            if (!act[k]) continue;
            if (!obs[k]) {
              errors[k] = "no observation";
              continue;
            }
            try {
              const Decision d = policies[k]->policy->decide(*obs[k], policies[k]->memory);
              h[k] = d.has_action;
              pushes[k] = d.action;
            } catch (const std::exception& e) {
              errors[k] = e.what();
            }
          }
        }
        for (size_t k = 0; k < n; ++k)
          if (!errors[k].empty()) throw Error("policy " + std::to_string(k) + ": " + errors[k]);
        return py::make_tuple(pushes, has);
      },
      py::arg("policies"), py::arg("observations"), py::arg("active") = py::none(),
      py::arg("threads") = 0,
      "every policy decides on its observation, in parallel without the GIL; returns (pushes, "
      "has_action array)");
}

}  // namespace

void py_bind_policies(py::module_& m) {
  bind_perception(m);
  bind_policy(m);
  m.def(
      "candidate_pushes",
      [](const Observation& obs) { return candidate_pushes(obs, estimate_objects(obs)); },
      py::arg("observation"), "the candidate pushes of an observation (blade slots, free run)");
  m.def("scene_seed", &bench_scene_seed, py::arg("seed"), py::arg("occluders"), py::arg("scene"),
        "the bench's seed of scene `scene` with `occluders` occluders for base seed `seed`");
  m.def("policies", [] {
    std::vector<std::string> names = {"scan", "gupta", "mdar", "dar",
                                      "der1", "der2",  "der3", "unveil"};
    for (const std::string& r : registered_policies()) names.push_back(r);
    return names;
  });
}

}  // namespace laxray
