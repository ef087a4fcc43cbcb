// Env and BatchEnv. BatchEnv's images and step results land in NumPy arrays (the caller's, or
// fresh ones), written by the C++ threads with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "base/error.hpp"
#include "bindings.hpp"
#include "engine/batch_env.hpp"
#include "engine/env.hpp"
#include "io/config_json.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

EnvConfig env_config(int max_actions, double reveal, const std::string& noise_json) {
  EnvConfig c;
  c.max_actions = max_actions;
  c.reveal = reveal;
  if (!noise_json.empty()) c.noise = noise_model_from_json(read_json_file(noise_json), noise_json);
  return c;
}

// a generator configuration from a scenario file's "generator" object (empty: the defaults)
GeneratorConfig generator_of(const std::string& scenario) {
  if (scenario.empty()) return {};
  const Json j = read_json_file(scenario);
  if (!j.contains("generator")) return {};
  return generator_config_from_json(j["generator"], scenario + ".generator");
}

py::dict step_dict(const EnvStep& s) {
  py::dict d;
  d["object"] = s.object;
  d["actual_distance"] = s.actual_distance;
  d["carried"] = s.carried;
  d["visible_fraction"] = s.visible_fraction;
  d["done"] = s.done;
  return d;
}

// the hidden state, for privileged tools: per object x, z, yaw
py::dict state_dict(const Env& env) {
  py::dict d;
  d["x"] = env.state().x;
  d["z"] = env.state().z;
  d["yaw"] = env.state().yaw;
  d["target"] = env.scene().model.target;
  return d;
}

template <class T>
T* out_array(py::object given, py::array_t<T>& fresh, int n, const char* name) {
  if (given.is_none()) {
    fresh = py::array_t<T>(n);
  } else {
    fresh = given.cast<py::array_t<T>>();
    if (fresh.ndim() != 1 || fresh.shape(0) != n || !(fresh.flags() & py::array::c_style))
      throw Error(std::string("BatchEnv.step: ") + name + " must be a contiguous array of " +
                  std::to_string(n));
    if (!given.is(fresh)) throw Error(std::string("BatchEnv.step: ") + name + " has another dtype");
  }
  return fresh.mutable_data();
}

void bind_env(py::module_& m) {
  py::class_<Env>(m, "Env", "one simulated shelf the caller steps: reset, observe, step")
      .def(py::init([](int max_actions, double reveal, const std::string& noise) {
             return std::make_unique<Env>(env_config(max_actions, reveal, noise));
           }),
           py::arg("max_actions") = 10, py::arg("reveal") = 0.9, py::arg("noise") = "")
      .def(
          "reset",
          [](Env& e, uint64_t seed, int occluders, const std::string& scenario) {
            const GeneratorConfig g = generator_of(scenario);
            py::gil_scoped_release release;
            e.reset(seed, occluders, g);
          },
          py::arg("seed"), py::arg("occluders"), py::arg("scenario") = "",
          "generate_scene(generator with `occluders`, seed); `scenario`: a scenario file whose "
          "\"generator\" object to use. With scene_seed(...) this is that Table I scene.")
      .def("observe", &Env::observe, py::call_guard<py::gil_scoped_release>())
      .def(
          "step",
          [](Env& e, const PushAction& a) {
            EnvStep s;
            {
              py::gil_scoped_release release;
              s = e.step(a);
            }
            return step_dict(s);
          },
          py::arg("push"))
      .def("state", &state_dict, "the hidden state (privileged: tools only, never a policy)")
      .def_property_readonly("visible_fraction", &Env::visible_fraction)
      .def_property_readonly("steps", &Env::steps)
      .def_property_readonly("revealed", &Env::revealed)
      .def_property_readonly("done", &Env::done);
}

void bind_batch_env(py::module_& m) {
  py::class_<BatchEnv>(m, "BatchEnv", "N environments stepped in parallel (OpenMP)")
      .def(py::init([](int n, int threads, int max_actions, double reveal,
                       const std::string& noise) {
             return std::make_unique<BatchEnv>(n, env_config(max_actions, reveal, noise), threads);
           }),
           py::arg("n"), py::arg("threads") = 0, py::arg("max_actions") = 10,
           py::arg("reveal") = 0.9, py::arg("noise") = "")
      .def_property_readonly("size", &BatchEnv::size)
      .def_property_readonly("threads", &BatchEnv::threads)
      .def(
          "env", [](BatchEnv& b, int i) -> Env& { return b.env(i); }, py::arg("i"),
          py::return_value_policy::reference_internal)
      .def(
          "reset",
          [](BatchEnv& b, py::array_t<uint64_t, py::array::c_style | py::array::forcecast> seeds,
             py::array_t<int, py::array::c_style | py::array::forcecast> occluders,
             const std::string& scenario) {
            if (seeds.size() != b.size() || occluders.size() != b.size())
              throw Error("BatchEnv.reset: seeds and occluders must have " +
                          std::to_string(b.size()) + " entries");
            const GeneratorConfig g = generator_of(scenario);
            py::gil_scoped_release release;
            b.reset(seeds.data(), occluders.data(), g);
          },
          py::arg("seeds"), py::arg("occluders"), py::arg("scenario") = "")
      .def(
          "observe",
          [](BatchEnv& b, py::object active) {
            py::array_t<uint8_t, py::array::c_style | py::array::forcecast> act;
            if (!active.is_none()) act = active.cast<decltype(act)>();
            if (!active.is_none() && act.size() != b.size())
              throw Error("BatchEnv.observe: active must have " + std::to_string(b.size()) +
                          " entries");
            std::vector<Observation> obs;
            {
              py::gil_scoped_release release;
              b.observe(obs, active.is_none() ? nullptr : act.data());
            }
            // moved into the Python objects: no image is copied
            py::list out;
            for (Observation& o : obs) out.append(py::cast(std::move(o)));
            return out;
          },
          py::arg("active") = py::none(),
          "every env's Observation (with `active`: the others empty); images are views")
      .def(
          "observe_arrays",
          [](BatchEnv& b) {
            const Camera& c = b.env(0).scene().model.camera;
            const std::vector<py::ssize_t> shape = {b.size(), c.height, c.width};
            py::array_t<float> depth(shape);
            py::array_t<uint8_t> labels(shape), mask(shape);
            float* d = depth.mutable_data();
            uint8_t *l = labels.mutable_data(), *t = mask.mutable_data();
            {
              py::gil_scoped_release release;
              b.observe_into(d, l, t);
            }
            return py::make_tuple(depth, labels, mask);
          },
          "(depth, labels, target_mask), each (n x height x width), written by the C++ threads")
      .def(
          "step",
          [](BatchEnv& b, const std::vector<PushAction>& pushes, py::object active,
             py::object object, py::object visible, py::object done) {
            const int n = b.size();
            if (static_cast<int>(pushes.size()) != n)
              throw Error("BatchEnv.step: pushes must have " + std::to_string(n) + " entries");
            py::array_t<uint8_t, py::array::c_style | py::array::forcecast> act;
            if (!active.is_none()) act = active.cast<decltype(act)>();
            if (!active.is_none() && act.size() != n)
              throw Error("BatchEnv.step: active must have " + std::to_string(n) + " entries");
            py::array_t<int> o;
            py::array_t<double> v;
            py::array_t<uint8_t> dn;
            BatchStepOut out;
            out.object = out_array(object, o, n, "object");
            out.visible_fraction = out_array(visible, v, n, "visible_fraction");
            out.done = out_array(done, dn, n, "done");
            const uint8_t* a = active.is_none() ? nullptr : act.data();
            {
              py::gil_scoped_release release;
              b.step(pushes.data(), a, out);
            }
            return py::make_tuple(o, v, dn);
          },
          py::arg("pushes"), py::arg("active") = py::none(), py::arg("object") = py::none(),
          py::arg("visible_fraction") = py::none(), py::arg("done") = py::none(),
          "push env i with pushes[i] where active[i]; returns (object, visible_fraction, done) "
          "arrays (the given ones, filled in place, or new ones)");
}

}  // namespace

void py_bind_env(py::module_& m) {
  bind_env(m);
  bind_batch_env(m);
}

}  // namespace laxray
