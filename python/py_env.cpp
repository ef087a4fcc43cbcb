// Env and BatchEnv. BatchEnv's images and step results land in NumPy arrays (the caller's, or
// fresh ones), written by the C++ threads with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "bindings.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/engine/batch_env.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/engine/env_snapshot.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/config_json.hpp"
#include "py_args.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// the range of the protocol's row `key` (bench_options.hpp): the bench's and the envs' one
const OptionRange& protocol_range(const char* key) {
  return protocol_spec(key, "protocol").range;
}

EnvConfig env_config(const std::string& who, py::handle max_actions, py::handle reveal,
                     py::handle noise) {
  EnvConfig c;
  const OptionRange& actions = protocol_range("max_actions");
  c.max_actions = int_arg(max_actions, who + ": max_actions", static_cast<int>(actions.lo),
                          static_cast<int>(actions.hi));
  c.reveal = real_arg(reveal, who + ": reveal");
  if (!protocol_range("reveal").contains(c.reveal))
    throw Error(who + ": reveal must be " + protocol_range("reveal").text());
  const std::string noise_json = str_arg(noise, who + ": noise");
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
  d["chain"] = s.chain;
  d["stop"] = push_stop_name(s.stop);
  d["visible_fraction"] = s.visible_fraction;
  d["done"] = s.done;
  // a pick-and-place's own fields (a push's dict is as before)
  if (s.kind == ActionKind::kPickPlace) {
    d["kind"] = "pick_place";
    d["outcome"] = pick_place_outcome_name(s.outcome);
    d["reason"] = s.reason;
    d["support"] = s.support;
    d.attr("pop")("stop");
    d.attr("pop")("actual_distance");
  }
  return d;
}

// the hidden state, for privileged tools: per object x, z, yaw
py::dict state_dict(const Env& env) {
  if (!env.ready()) throw Error("Env.state: before reset()");
  py::dict d;
  d["x"] = env_state(env).x;
  d["z"] = env_state(env).z;
  d["yaw"] = env_state(env).yaw;
  // what each object rests on (-1: the floor)
  std::vector<int> support;
  for (size_t i = 0; i < env_state(env).x.size(); ++i)
    support.push_back(support_of(env_state(env), i));
  d["support"] = support;
  d["target"] = env_scene(env).model.target;
  return d;
}

// an output array: the caller's (1-D, n entries, contiguous, writeable, exactly dtype T) or a
// fresh one
template <class T>
T* out_array(py::object given, py::array_t<T>& fresh, int n, const char* name) {
  const std::string what = std::string("BatchEnv.step: ") + name;
  if (given.is_none()) {
    fresh = py::array_t<T>(n);
    return fresh.mutable_data();
  }
  if (!py::isinstance<py::array>(given)) throw py::type_error(what + " must be a NumPy array");
  const py::array a = given.cast<py::array>();
  const py::dtype want = py::dtype::of<T>();
  if (a.dtype().kind() != want.kind() || a.dtype().itemsize() != want.itemsize())
    throw py::type_error(what + " must have dtype " +
                         py::str(want.attr("name")).cast<std::string>() + " (got " +
                         py::str(a.dtype().attr("name")).cast<std::string>() + ")");
  if (a.ndim() != 1 || a.shape(0) != n || !(a.flags() & py::array::c_style) || !a.writeable())
    throw Error(what + " must be a contiguous writeable array of " + std::to_string(n));
  fresh = given.cast<py::array_t<T>>();
  return fresh.mutable_data();
}

// every env of the batch, for the thread guard
std::vector<const void*> batch_objects(const BatchEnv& b) {
  std::vector<const void*> o = {&b};
  for (int i = 0; i < b.size(); ++i) o.push_back(&b.env(i));
  return o;
}

// the actions of a batched step: n PushAction or PickPlaceAction (None allowed where the env is
// inactive)
std::vector<Action> batch_actions(py::handle pushes, const std::vector<uint8_t>& active, size_t n) {
  if (!py::isinstance<py::sequence>(pushes) || py::isinstance<py::str>(pushes))
    throw py::type_error("BatchEnv.step: pushes must be a list of " + std::to_string(n) +
                         " laxray.PushAction or laxray.PickPlaceAction");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(pushes);
  if (seq.size() != n)
    throw Error("BatchEnv.step: pushes must have " + std::to_string(n) + " entries (got " +
                std::to_string(seq.size()) + ")");
  std::vector<Action> out(n);
  for (size_t i = 0; i < n; ++i) {
    const py::object p = seq[i];
    if (p.is_none() && !active[i]) continue;
    if (py::isinstance<PushAction>(p))
      out[i] = push_action(p.cast<PushAction>());
    else if (py::isinstance<PickPlaceAction>(p))
      out[i] = pick_place_action(p.cast<PickPlaceAction>());
    else
      throw py::type_error("BatchEnv.step: pushes[" + std::to_string(i) +
                           "] must be a laxray.PushAction or laxray.PickPlaceAction");
  }
  return out;
}

std::vector<uint8_t> active_arg(py::handle active, int n, const std::string& who) {
  if (active.is_none()) return std::vector<uint8_t>(static_cast<size_t>(n), 1);
  return mask_array(active, static_cast<size_t>(n), who + ": active");
}

// the colour picture of the env's current state: a shaded render of the camera's model (with
// its jitter, when noisy) at the true state, coloured as `laxray render` colours it
py::array_t<uint8_t> render_rgb(Env& e) {
  if (!e.ready()) throw Error("Env.render_rgb: reset() first");
  InUse use({&e}, "this Env");
  std::vector<uint8_t> rgb;
  int width = 0, height = 0;
  {
    py::gil_scoped_release release;
    Renderer renderer(e.view_model());
    renderer.set_state(env_state(e));
    Frame frame;
    renderer.render(frame, true);
    colorize(e.view_model(), frame, rgb);
    width = frame.width;
    height = frame.height;
  }
  py::array_t<uint8_t> out({height, width, 3});
  std::memcpy(out.mutable_data(), rgb.data(), rgb.size());
  return out;
}

// privileged save / restore (engine/env_snapshot.hpp): the snapshot is immutable, so one saved
// state can be restored any number of times, into this env or another of its configuration
EnvSnapshot save_snapshot(Env& e) {
  InUse use({&e}, "this Env");
  py::gil_scoped_release release;
  return save_env_snapshot(e);
}

void restore_snapshot(Env& e, py::object snapshot) {
  if (!py::isinstance<EnvSnapshot>(snapshot))
    throw py::type_error(
        "Env.restore_state_privileged: snapshot must be a laxray.EnvSnapshot (from "
        "save_state_privileged()), not " +
        py::str(py::type::handle_of(snapshot).attr("__name__")).cast<std::string>());
  const EnvSnapshot& s = snapshot.cast<const EnvSnapshot&>();
  const std::string differs = env_config_difference(e.config(), s.config);
  if (!differs.empty())
    throw Error(
        "Env.restore_state_privileged: snapshot was saved from an env of another "
        "configuration (" +
        differs + " differs)");
  InUse use({&e}, "this Env");
  py::gil_scoped_release release;
  restore_env_snapshot(e, s);
}

void bind_snapshot(py::module_& m) {
  py::class_<EnvSnapshot>(m, "EnvSnapshot",
                          "privileged: an Env's whole state (scene, true poses, frame, noise "
                          "keys and counters), from Env.save_state_privileged(); immutable, "
                          "restored by Env.restore_state_privileged(). For planners and tools, "
                          "never a policy. Does not pickle.")
      .def_property_readonly(
          "ready", [](const EnvSnapshot& s) { return s.ready; }, "the env had been reset")
      .def_property_readonly(
          "steps", [](const EnvSnapshot& s) { return s.steps; }, "pushes executed in its episode")
      .def_property_readonly(
          "episode", [](const EnvSnapshot& s) { return s.episode; },
          "its episode id (Observation.episode)");
}

void bind_env(py::module_& m) {
  bind_snapshot(m);
  py::class_<Env>(m, "Env",
                  "one simulated shelf the caller steps: reset(seed, occluders), observe(), "
                  "step(push). One thread at a time (another thread gets laxray.Error).")
      .def(py::init([](py::object max_actions, py::object reveal, py::object noise) {
             return std::make_unique<Env>(env_config("Env", max_actions, reveal, noise));
           }),
           py::arg("max_actions") = kDefaultMaxActions, py::arg("reveal") = kDefaultReveal,
           py::arg("noise") = "",
           "max_actions: the push budget (Table I: 10); reveal: the visible fraction that counts "
           "as revealed, in (0, 1]; noise: a noise model JSON file ('' = none)")
      .def(
          "reset",
          [](Env& e, py::object seed, py::object occluders, py::object scenario) {
            const uint64_t s = seed_arg(seed, "Env.reset: seed");
            const auto [lo, hi] = occluder_bounds();
            const int occ = int_arg(occluders, "Env.reset: occluders", lo, hi);
            const GeneratorConfig g = generator_of(str_arg(scenario, "Env.reset: scenario"));
            InUse use({&e}, "this Env");
            py::gil_scoped_release release;
            e.reset(s, occ, g);
          },
          py::arg("seed"), py::arg("occluders"), py::arg("scenario") = "",
          "a new episode on generate_scene(generator with `occluders`, seed); seed in "
          "[0, 2**64). `scenario`: a scenario file whose \"generator\" object to use. With "
          "scene_seed(...) this is that Table I scene.")
      .def(
          "observe",
          [](Env& e) {
            InUse use({&e}, "this Env");
            py::gil_scoped_release release;
            return e.observe();
          },
          "what the robot sees now (an Observation; noise applied when configured). step() "
          "reads the pushed label in the last one.")
      .def(
          "step",
          [](Env& e, py::object push) {
            Action a;
            if (py::isinstance<PushAction>(push))
              a = push_action(push.cast<PushAction>());
            else if (py::isinstance<PickPlaceAction>(push))
              a = pick_place_action(push.cast<PickPlaceAction>());
            else
              throw py::type_error(
                  "Env.step: push must be a laxray.PushAction or laxray.PickPlaceAction, not " +
                  py::str(py::type::handle_of(push).attr("__name__")).cast<std::string>());
            InUse use({&e}, "this Env");
            EnvStep s;
            {
              py::gil_scoped_release release;
              s = e.step(a);
            }
            return step_dict(s);
          },
          py::arg("push"),
          "execute `push` (a PushAction, or a PickPlaceAction of the suction tool) on the true "
          "geometry; returns {object, actual_distance, carried, chain, stop, visible_fraction, "
          "done}, for a pick-and-place {object, carried, chain, visible_fraction, done, kind: "
          "'pick_place', outcome: placed | covered | unseen | blocked | missed, reason, "
          "support}. laxray.Error (nothing changes) before reset, after done, without an "
          "observe() since the last step, or for a label the last observation does not show; "
          "for a pick-and-place also for the target's label, a non-finite translation or the "
          "target as the new support.")
      .def("state", &state_dict,
           "the hidden state {x, z, yaw, target} (privileged: tools only, never a policy)")
      .def("save_state_privileged", &save_snapshot,
           "privileged: a copy of the env's whole state (a laxray.EnvSnapshot: the scene, the "
           "true poses, the frame, the noise keys and counters), for a planner to go back to")
      .def("restore_state_privileged", &restore_snapshot, py::arg("snapshot"),
           "privileged: the env as it was when `snapshot` was saved (from it, or from another "
           "env of the same configuration: laxray.Error naming the field otherwise, nothing "
           "changes); then the same pushes give the same observations and steps, bit for bit")
      .def("render_rgb", &render_rgb,
           "a shaded colour picture of the shelf now, from the camera: (height x width x 3) "
           "uint8, a new array (the picture `laxray render` writes as rgb.png; what "
           "ShelfEnv(render_mode=\"rgb_array\").render() returns). laxray.Error before reset.")
      .def_property_readonly("visible_fraction", &Env::visible_fraction,
                             "the target's visible fraction now")
      .def_property_readonly("steps", &Env::steps, "pushes executed in this episode")
      .def_property_readonly("revealed", &Env::revealed, "visible fraction >= reveal")
      .def_property_readonly("done", &Env::done, "revealed or the push budget spent")
      .def_property_readonly("ready", &Env::ready, "reset at least once");
}

// BatchEnv's methods, each a function: the class definition below stays a list of names and
// their documentation

void batch_reset(BatchEnv& b, py::object seeds, py::object occluders, py::object scenario,
                 py::object active) {
  const size_t n = static_cast<size_t>(b.size());
  const std::vector<uint64_t> s = seeds_array(seeds, n, "BatchEnv.reset: seeds");
  const auto [lo, hi] = occluder_bounds();
  const std::vector<int> occ = int_array(occluders, n, "BatchEnv.reset: occluders", lo, hi);
  const GeneratorConfig g = generator_of(str_arg(scenario, "BatchEnv.reset: scenario"));
  const std::vector<uint8_t> act = active_arg(active, b.size(), "BatchEnv.reset");
  before_threads(b.threads(), "BatchEnv.reset");
  InUse use(batch_objects(b), "this BatchEnv");
  py::gil_scoped_release release;
  b.reset(s.data(), occ.data(), g, act.data());
}

void check_ready(const BatchEnv& b, const std::vector<uint8_t>& active, const std::string& who) {
  for (int i = 0; i < b.size(); ++i)
    if (active[static_cast<size_t>(i)] && !b.env(i).ready())
      throw Error(who + ": env " + std::to_string(i) + " before reset()");
}

py::list batch_observe(BatchEnv& b, py::object active) {
  const std::vector<uint8_t> act = active_arg(active, b.size(), "BatchEnv.observe");
  check_ready(b, act, "BatchEnv.observe");
  before_threads(b.threads(), "BatchEnv.observe");
  InUse use(batch_objects(b), "this BatchEnv");
  std::vector<Observation> obs;
  {
    py::gil_scoped_release release;
    b.observe(obs, act.data());
  }
  // moved into the Python objects: no image is copied
  py::list out;
  for (size_t i = 0; i < obs.size(); ++i)
    out.append(act[i] ? py::cast(std::move(obs[i])) : py::none());
  return out;
}

py::tuple batch_observe_arrays(BatchEnv& b) {
  check_ready(b, std::vector<uint8_t>(static_cast<size_t>(b.size()), 1), "BatchEnv.observe_arrays");
  before_threads(b.threads(), "BatchEnv.observe_arrays");
  const Camera& c = env_scene(b.env(0)).model.camera;
  const std::vector<py::ssize_t> shape = {b.size(), c.height, c.width};
  py::array_t<float> depth(shape);
  py::array_t<uint8_t> labels(shape), mask(shape);
  float* d = depth.mutable_data();
  uint8_t *l = labels.mutable_data(), *t = mask.mutable_data();
  InUse use(batch_objects(b), "this BatchEnv");
  {
    py::gil_scoped_release release;
    b.observe_into(d, l, t);
  }
  return py::make_tuple(depth, labels, mask);
}

py::tuple batch_step(BatchEnv& b, py::object pushes, py::object active, py::object object,
                     py::object visible, py::object done, py::object actual, py::object carried,
                     py::object outcome) {
  const int n = b.size();
  const std::vector<uint8_t> act = active_arg(active, n, "BatchEnv.step");
  const std::vector<Action> actions = batch_actions(pushes, act, static_cast<size_t>(n));
  before_threads(b.threads(), "BatchEnv.step");
  py::array_t<int> o, cr;
  py::array_t<double> v, ad;
  py::array_t<uint8_t> dn;
  py::array_t<int8_t> oc;
  BatchStepOut out;
  out.object = out_array(object, o, n, "object");
  out.visible_fraction = out_array(visible, v, n, "visible_fraction");
  out.done = out_array(done, dn, n, "done");
  // optional outputs: only when the caller gives the arrays
  if (!actual.is_none()) out.actual_distance = out_array(actual, ad, n, "actual_distance");
  if (!carried.is_none()) out.carried = out_array(carried, cr, n, "carried");
  if (!outcome.is_none()) out.outcome = out_array(outcome, oc, n, "outcome");
  InUse use(batch_objects(b), "this BatchEnv");
  {
    py::gil_scoped_release release;
    b.step(actions.data(), act.data(), out);
  }
  return py::make_tuple(o, v, dn);
}

std::unique_ptr<BatchEnv> new_batch_env(py::object n, py::object threads, py::object max_actions,
                                        py::object reveal, py::object noise) {
  const int count = int_arg(n, "BatchEnv: n", 1, 1 << 20);
  const int t = int_arg(threads, "BatchEnv: threads", 0, 1 << 12);
  return std::make_unique<BatchEnv>(count, env_config("BatchEnv", max_actions, reveal, noise), t);
}

void bind_batch_env(py::module_& m) {
  py::class_<BatchEnv>(m, "BatchEnv",
                       "N environments stepped in parallel (OpenMP, GIL released); results "
                       "are the same for any thread count. One thread at a time.")
      .def(py::init(&new_batch_env), py::arg("n"), py::arg("threads") = 0,
           py::arg("max_actions") = kDefaultMaxActions, py::arg("reveal") = kDefaultReveal,
           py::arg("noise") = "",
           "n >= 1 environments; threads >= 0 (0: all cores); the rest as Env")
      .def_property_readonly("size", &BatchEnv::size, "the number of environments")
      .def_property_readonly("threads", &BatchEnv::threads, "the threads a batched call uses")
      .def(
          "env",
          [](BatchEnv& b, py::object i) -> Env& { return b.env(int_arg(i, "BatchEnv.env: i")); },
          py::arg("i"), py::return_value_policy::reference_internal,
          "environment i, 0 <= i < size (laxray.Error otherwise); it keeps the batch alive")
      .def("reset", &batch_reset, py::arg("seeds"), py::arg("occluders"), py::arg("scenario") = "",
           py::arg("active") = py::none(),
           "env i to generate_scene(occluders[i], seeds[i]) (with `active`, a bool/0-1 mask: "
           "only those), in parallel; seeds: n integers in [0, 2**64), occluders: n integers "
           ">= 0 (every entry is checked). All or nothing: an error leaves every env as it was.")
      .def("observe", &batch_observe, py::arg("active") = py::none(),
           "every env's Observation (with `active`, a bool/0-1 mask of n: None for the others); "
           "images are views")
      .def("observe_arrays", &batch_observe_arrays,
           "(depth, labels, target_mask), each (n x height x width), written by the C++ "
           "threads; counts as every env's observe()")
      .def("step", &batch_step, py::arg("pushes"), py::arg("active") = py::none(),
           py::arg("object") = py::none(), py::arg("visible_fraction") = py::none(),
           py::arg("done") = py::none(), py::arg("actual_distance") = py::none(),
           py::arg("carried") = py::none(), py::arg("outcome") = py::none(),
           "step env i with pushes[i] (a PushAction, or a PickPlaceAction of the suction tool) "
           "where active[i] (a bool/0-1 mask; None: all); returns (object int32, "
           "visible_fraction float64, done uint8) arrays (the given ones, filled in place, or "
           "new ones); actual_distance (float64), carried (int32) and outcome (int8: a "
           "pick-and-place's index in PICK_PLACE_OUTCOMES, -1 for a push or no step) arrays, "
           "when given, are filled too. All or nothing: every action is checked before any env "
           "moves.");
}

}  // namespace

void py_bind_env(py::module_& m) {
  // the pick-and-place outcomes' names, indexed by BatchEnv.step's outcome codes
  py::tuple outcomes(static_cast<size_t>(PickPlaceResult::Outcome::kMissed) + 1);
  for (size_t k = 0; k < outcomes.size(); ++k)
    outcomes[k] = pick_place_outcome_name(static_cast<PickPlaceResult::Outcome>(k));
  m.attr("PICK_PLACE_OUTCOMES") = outcomes;
  bind_env(m);
  bind_batch_env(m);
}

}  // namespace laxray
