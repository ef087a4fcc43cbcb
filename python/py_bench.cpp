// laxray.bench(): the C++ bench (same scenes, statistics, JSON and trace hashes as `laxray
// bench`), with Python policies registered beside the built-in ones for the run.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "base/error.hpp"
#include "bench/bench.hpp"
#include "bench/bench_result.hpp"
#include "bindings.hpp"
#include "io/config_json.hpp"
#include "policies/policy.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// A Python policy: an object with `name` and decide(observation, memory) returning a
// PushAction or None; `memory` is a dict, fresh for each rollout. Called from the bench's
// threads: it takes the GIL for the call only, and turns a Python exception into an Error.
// the Python object behind a registered policy, shared by the factory and the policies it
// makes: copies of the shared_ptr need no GIL, the last one releases the object under the GIL
using PyHandle = std::shared_ptr<py::object>;
PyHandle hold(py::object o) {
  return PyHandle(new py::object(std::move(o)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

class PythonPolicy : public Policy {
 public:
  PythonPolicy(PyHandle impl, std::string name) : impl_(std::move(impl)), name_(std::move(name)) {
    py::gil_scoped_acquire gil;
    memory_ = py::dict();
  }
  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    memory_ = py::object();
  }
  std::string name() const override { return name_; }
  Decision decide(const Observation& obs, PolicyMemory&) override {
    py::gil_scoped_acquire gil;
    Decision d;
    try {
      py::object r =
          impl_->attr("decide")(py::cast(obs, py::return_value_policy::reference), memory_);
      if (!r.is_none()) {
        d.action = r.cast<PushAction>();
        d.has_action = true;
      }
    } catch (py::error_already_set& e) {
      throw Error("policy " + name_ + ": " + e.what());
    } catch (const py::cast_error&) {
      throw Error("policy " + name_ + ": decide() must return a laxray.PushAction or None");
    }
    return d;
  }

 private:
  PyHandle impl_;
  std::string name_;
  py::object memory_;
};

// the Python policies among `policies`, registered under their names while the run lasts
struct Registered {
  std::vector<std::string> names;
  ~Registered() {
    for (const std::string& n : names) unregister_policy(n);
  }
};

std::vector<std::string> policy_names(const py::list& policies, Registered& reg) {
  std::vector<std::string> names;
  for (py::handle p : policies) {
    if (py::isinstance<py::str>(p)) {
      names.push_back(p.cast<std::string>());
      continue;
    }
    if (!py::hasattr(p, "name") || !py::hasattr(p, "decide"))
      throw Error("bench: a policy must be a name or an object with `name` and decide()");
    const std::string name = p.attr("name").cast<std::string>();
    PyHandle impl = hold(py::reinterpret_borrow<py::object>(p));
    register_policy(name, [impl, name](Perception&, const PolicyOptions&) {
      return std::make_unique<PythonPolicy>(impl, name);
    });
    reg.names.push_back(name);
    names.push_back(name);
  }
  return names;
}

// the configuration as `laxray bench` builds it: scenario file, then the given overrides
BenchConfig bench_config(const py::kwargs& kw, const std::vector<std::string>& policies) {
  BenchConfig c;
  auto given = [&](const char* k) { return kw.contains(k) && !kw[k].is_none(); };
  if (given("config")) {
    const std::string path = kw["config"].cast<std::string>();
    apply_bench_config_json(c, read_json_file(path), path);
  }
  if (!policies.empty()) c.policies = policies;
  if (given("occluders")) c.occluders = kw["occluders"].cast<std::vector<int>>();
  if (given("scenes")) c.scenes = kw["scenes"].cast<int>();
  if (given("seed")) c.seed = kw["seed"].cast<uint64_t>();
  if (given("max_actions")) c.max_actions = kw["max_actions"].cast<int>();
  if (given("reveal")) c.reveal = kw["reveal"].cast<double>();
  if (given("horizons")) c.horizons = kw["horizons"].cast<std::vector<int>>();
  if (given("perception")) c.perception = kw["perception"].cast<std::string>();
  if (given("fcn_model")) c.fcn_model = kw["fcn_model"].cast<std::string>();
  if (given("noise")) {
    const std::string path = kw["noise"].cast<std::string>();
    c.noise = noise_model_from_json(read_json_file(path), path);
  }
  if (given("shard")) parse_shard(kw["shard"].cast<std::string>(), c.shard_index, c.shard_count);
  return c;
}

const std::vector<std::string> kBenchKeys = {
    "config",     "occluders", "scenes", "seed",  "max_actions", "reveal", "horizons",
    "perception", "fcn_model", "noise",  "shard", "threads",     "out",    "markdown"};

py::object bench(py::object policies, const py::kwargs& kw) {
  for (auto item : kw) {
    const std::string k = item.first.cast<std::string>();
    if (std::find(kBenchKeys.begin(), kBenchKeys.end(), k) == kBenchKeys.end())
      throw Error("bench: unknown argument \"" + k + "\"");
  }
  Registered reg;
  const std::vector<std::string> names =
      policies.is_none() ? std::vector<std::string>{} : policy_names(policies, reg);
  BenchConfig config = bench_config(kw, names);
  finalize_bench_config(config);
  auto text = [&](const char* k) {
    return kw.contains(k) && !kw[k].is_none() ? kw[k].cast<std::string>() : std::string();
  };
  const std::string out = text("out"), markdown = text("markdown");
  if (!out.empty()) check_output_path(out, "out");
  if (!markdown.empty()) check_output_path(markdown, "markdown");
  BenchRunOptions run;
  run.threads = kw.contains("threads") && !kw["threads"].is_none() ? kw["threads"].cast<int>() : 0;
  if (run.threads < 0) throw Error("bench: threads must be >= 1");
  std::string json;
  {
    py::gil_scoped_release release;
    const Json result = bench_result_json(run_bench(config, run));
    write_bench_files(result, out, markdown);
    json = result.dump();
  }
  return py::module_::import("json").attr("loads")(json);
}

}  // namespace

void py_bind_bench(py::module_& m) {
  m.def("bench", &bench, py::arg("policies") = py::none(),
        "run the Table I protocol like `laxray bench` and return its result JSON (a dict); "
        "policies: names and Python policy objects (name, decide(observation, memory) -> "
        "PushAction | None); keywords as the command's flags: config, occluders, scenes, seed, "
        "max_actions, reveal, horizons, perception, fcn_model, noise, shard, threads, out, "
        "markdown");
  py::register_exception<Error>(m, "Error", PyExc_ValueError);
}

}  // namespace laxray
