// laxray.bench(): the C++ bench (same scenes, statistics, JSON and trace hashes as `laxray
// bench`), with Python policies registered beside the built-in ones for the run.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/policies/policy.hpp"
#include "py_args.hpp"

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
  // a fresh memory dict for each rollout
  void reset() override {
    py::gil_scoped_acquire gil;
    memory_ = py::dict();
  }
  Decision decide(const Observation& obs) override {
    py::gil_scoped_acquire gil;
    Decision d;
    try {
      py::object r =
          impl_->attr("decide")(py::cast(obs, py::return_value_policy::reference), memory_);
      // a push, or the suction tool's pick-and-place
      if (py::isinstance<PickPlaceAction>(r)) {
        d.kind = ActionKind::kPickPlace;
        d.pick_place = r.cast<PickPlaceAction>();
        d.has_action = true;
      } else if (!r.is_none()) {
        d.action = r.cast<PushAction>();
        d.has_action = true;
      }
    } catch (py::error_already_set& e) {
      throw Error("policy " + name_ + ": " + e.what());
    } catch (const py::cast_error&) {
      throw Error("policy " + name_ +
                  ": decide() must return a laxray.PushAction, a laxray.PickPlaceAction or None");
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

std::vector<std::string> policy_names(py::handle policies, Registered& reg) {
  if (py::isinstance<py::str>(policies) || !py::isinstance<py::sequence>(policies))
    throw py::type_error(
        "bench: policies must be a list of names and policy objects (e.g. "
        "[\"dar\"]), not " +
        py::str(py::type::handle_of(policies).attr("__name__")).cast<std::string>());
  std::vector<std::string> names;
  for (py::handle p : policies) {
    if (py::isinstance<py::str>(p)) {
      names.push_back(p.cast<std::string>());
      continue;
    }
    if (!py::hasattr(p, "name") || !py::hasattr(p, "decide"))
      throw Error("bench: a policy must be a name or an object with `name` and decide()");
    const std::string name = str_arg(p.attr("name"), "bench: a policy's name");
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
  // the package's bundled model (laxray/__init__.py), before a config file may name another
  if (kw.contains("_default_fcn_model"))
    c.fcn_model = str_arg(kw["_default_fcn_model"], "bench: _default_fcn_model");
  auto given = [&](const char* k) { return kw.contains(k) && !kw[k].is_none(); };
  auto text = [&](const char* k) { return str_arg(kw[k], std::string("bench: ") + k); };
  if (given("config")) {
    const std::string path = text("config");
    apply_bench_config_json(c, read_json_file(path), path);
  }
  if (!policies.empty()) c.policies = policies;
  // a noise model file (a path, as --noise), or the noise section as a dict (below)
  if (given("noise") && py::isinstance<py::str>(kw["noise"])) {
    const std::string path = text("noise");
    c.noise = noise_model_from_json(read_json_file(path), path);
  }
  if (given("shard")) parse_shard(text("shard"), c.shard_index, c.shard_count);
  for (const BenchSection& s : bench_sections()) {
    if (s.name.empty()) {
      // the protocol's keys (occluders, scenes, seed, max_actions, reveal, ...) through their
      // rows
      for (const auto& row : s.table->rows()) {
        const std::string& k = row.spec.key;
        if (given(k.c_str()))
          s.table->set(c, k, option_arg(row.spec, kw[k.c_str()], "bench: " + k), "bench", "bench");
      }
    } else if (given(s.name.c_str()) &&
               !(s.name == "noise" && py::isinstance<py::str>(kw["noise"]))) {
      // the option sections, as dicts (a scenario file's sections, docs/options.md)
      apply_options_dict(*s.table, c, kw[s.name.c_str()], "bench: " + s.name, s.name);
    }
  }
  return c;
}

// the command's own keywords; every key of the protocol's rows and every option section's name
// is one too (bench_sections)
const std::vector<std::string> kBenchKeys = {
    "config", "noise", "shard", "threads", "out", "markdown", "_default_fcn_model"};

bool bench_key(const std::string& k) {
  if (std::find(kBenchKeys.begin(), kBenchKeys.end(), k) != kBenchKeys.end()) return true;
  for (const BenchSection& s : bench_sections())
    if (s.name.empty() ? s.table->find(k) != nullptr : s.name == k) return true;
  return false;
}

py::object bench(py::object policies, const py::kwargs& kw) {
  for (auto item : kw) {
    const std::string k = item.first.cast<std::string>();
    if (!bench_key(k)) throw Error("bench: unknown argument \"" + k + "\"");
  }
  Registered reg;
  const std::vector<std::string> names =
      policies.is_none() ? std::vector<std::string>{} : policy_names(policies, reg);
  BenchConfig config = bench_config(kw, names);
  finalize_bench_config(config);
  auto text = [&](const char* k) {
    return kw.contains(k) && !kw[k].is_none() ? str_arg(kw[k], std::string("bench: ") + k)
                                              : std::string();
  };
  const std::string out = text("out"), markdown = text("markdown");
  if (!out.empty()) check_output_path(out, "out");
  if (!markdown.empty()) check_output_path(markdown, "markdown");
  BenchRunOptions run;
  // 0 (the default): every core
  run.threads = kw.contains("threads") && !kw["threads"].is_none()
                    ? int_arg(kw["threads"], "bench: threads", 0, 1 << 12)
                    : 0;
  before_threads(run.threads, "bench");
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
  // the protocol's keys and the option sections' names from their tables (bench_sections), as
  // laxray options lists them
  std::string keys = "config", sections;
  for (const BenchSection& s : bench_sections()) {
    if (!s.name.empty()) sections += (sections.empty() ? "" : ", ") + s.name;
    if (s.name.empty())
      for (const std::string& k : s.table->keys()) keys += ", " + k;
  }
  m.def("bench", &bench, py::arg("policies") = py::none(),
        ("run the Table I protocol like `laxray bench` and return its result JSON (a dict); "
         "policies: names and Python policy objects (name, decide(observation, memory) -> "
         "PushAction | None); keywords as the command's flags: " +
         keys + ", noise, shard, threads, out, markdown; and the option sections as dicts: " +
         sections + " (docs/options.md), e.g. belief={\"samples\": 16}")
            .c_str());
  py::register_exception<Error>(m, "Error", PyExc_ValueError).attr("__doc__") =
      "laxray's error (a ValueError): a bad argument value, file or configuration, named in "
      "the message; the call changed nothing";
}

}  // namespace laxray
