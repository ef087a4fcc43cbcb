// Observation (images as NumPy views that keep the observation alive), PushAction and
// PickPlaceAction.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <string>

#include "bindings.hpp"
#include "laxray/base/action.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/io/scene_io.hpp"
#include "py_args.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// a (height x width) view of one of the observation's images; `self` owns the buffer
template <class T>
py::array image_view(const Observation& obs, const std::vector<T>& v, py::handle self) {
  // an observation without images (e.g. made by hand) has no view to give
  if (v.size() != obs.pixels())
    throw Error("Observation: its images do not match its camera (" + std::to_string(v.size()) +
                " pixels, camera " + std::to_string(obs.width()) + "x" +
                std::to_string(obs.height()) + ")");
  const std::vector<py::ssize_t> shape = {obs.height(), obs.width()};
  py::array a = py::array_t<T>(shape, v.data(), self);
  // read-only: the observation is what was seen
  a.attr("flags").attr("writeable") = false;
  return a;
}

std::array<double, 3> triple(const double* v) {
  return {v[0], v[1], v[2]};
}

uint8_t label_arg(py::handle v) {
  return static_cast<uint8_t>(int_arg(v, "PushAction.label", 0, 255));
}

int side_arg(py::handle v) {
  const int side = int_arg(v, "PushAction.side", -1, 1);
  return side;
}

bool same(const PushAction& a, const PushAction& b) {
  for (int k = 0; k < 3; ++k)
    if (a.q_shelf[k] != b.q_shelf[k] || a.q_camera[k] != b.q_camera[k]) return false;
  return a.label == b.label && a.side == b.side && a.distance == b.distance &&
         a.pixel_shift == b.pixel_shift;
}

// pickling: every field, in declaration order
py::tuple action_state(const PushAction& a) {
  return py::make_tuple(a.label, a.side, a.distance, a.pixel_shift, triple(a.q_shelf),
                        triple(a.q_camera));
}

PushAction action_from_state(const py::tuple& t) {
  if (t.size() != 6) throw Error("PushAction: a pickled state has 6 fields");
  PushAction a;
  a.label = label_arg(t[0]);
  a.side = side_arg(t[1]);
  a.distance = real_arg(t[2], "PushAction.distance");
  a.pixel_shift = int_arg(t[3], "PushAction.pixel_shift");
  const auto qs = t[4].cast<std::array<double, 3>>(), qc = t[5].cast<std::array<double, 3>>();
  for (int k = 0; k < 3; ++k) {
    a.q_shelf[k] = qs[static_cast<size_t>(k)];
    a.q_camera[k] = qc[static_cast<size_t>(k)];
  }
  return a;
}

namespace {

// an Observation as pickle state: (camera JSON, shelf JSON, target (w, d, h), blade, depth,
// labels and target mask as bytes, episode, step, reveal); doubles round-trip exactly through
// JSON. A state of 9 (pickled before reveal was part of it) gets the default reveal.
py::tuple observation_state(const Observation& o) {
  const auto bytes = [](const void* p, size_t n) {
    return py::bytes(static_cast<const char*>(p), n);
  };
  return py::make_tuple(camera_to_json(o.camera).dump(), shelf_to_json(o.shelf).dump(),
                        py::make_tuple(o.target.width, o.target.depth, o.target.height),
                        o.blade_thickness, bytes(o.depth.data(), o.depth.size() * sizeof(float)),
                        bytes(o.labels.data(), o.labels.size()),
                        bytes(o.target_mask.data(), o.target_mask.size()), o.episode, o.step,
                        o.reveal);
}

Observation observation_from_fields(const py::tuple& t) {
  Observation o;
  o.camera = camera_from_json(Json::parse(t[0].cast<std::string>()), "pickled Observation");
  o.shelf = shelf_from_json(Json::parse(t[1].cast<std::string>()), "pickled Observation");
  const py::tuple target = t[2].cast<py::tuple>();
  o.target = {target[0].cast<double>(), target[1].cast<double>(), target[2].cast<double>()};
  o.blade_thickness = t[3].cast<double>();
  const std::string depth = t[4].cast<std::string>(), labels = t[5].cast<std::string>(),
                    mask = t[6].cast<std::string>();
  if (depth.size() != o.pixels() * sizeof(float) || labels.size() != o.pixels() ||
      mask.size() != o.pixels())
    throw Error("Observation: pickled images do not match the camera's size");
  o.depth.resize(o.pixels());
  std::memcpy(o.depth.data(), depth.data(), depth.size());
  o.labels.assign(labels.begin(), labels.end());
  o.target_mask.assign(mask.begin(), mask.end());
  o.episode = t[7].cast<uint64_t>();
  o.step = t[8].cast<int>();
  if (t.size() > 9) o.reveal = t[9].cast<double>();
  validate_observation(o);
  return o;
}

// a corrupt state (bad JSON, a field of the wrong type) is one laxray.Error, never another
// exception type
Observation observation_from_state(const py::tuple& t) {
  if (t.size() != 9 && t.size() != 10) throw Error("Observation: not a pickled laxray.Observation");
  try {
    return observation_from_fields(t);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("Observation: not a pickled laxray.Observation (") + e.what() + ")");
  }
}

}  // namespace

void bind_observation(py::module_& m) {
  py::class_<Observation>(m, "Observation",
                          "what the robot sees: depth (m), occluder labels, target mask")
      .def_property_readonly("width", &Observation::width, "image width (pixels)")
      .def_property_readonly("height", &Observation::height, "image height (pixels)")
      .def_property_readonly(
          "depth",
          [](py::object self) {
            const Observation& o = self.cast<const Observation&>();
            return image_view(o, o.depth, self);
          },
          "(height x width) float32 camera depth in m, 0 = no return; a view, no copy")
      .def_property_readonly(
          "labels",
          [](py::object self) {
            const Observation& o = self.cast<const Observation&>();
            return image_view(o, o.labels, self);
          },
          "(height x width) uint8 occluder label, 0 elsewhere; a view, no copy")
      .def_property_readonly(
          "target_mask",
          [](py::object self) {
            const Observation& o = self.cast<const Observation&>();
            return image_view(o, o.target_mask, self);
          },
          "(height x width) uint8, 1 where the target is seen; a view, no copy")
      .def_readonly("blade_thickness", &Observation::blade_thickness,
                    "the blade's thickness (m), which the robot knows without looking")
      .def_readonly("reveal", &Observation::reveal,
                    "the task's goal: the seen share of the target that counts as revealed (the "
                    "environment's threshold); policies that plan for it read it here")
      .def_readonly("episode", &Observation::episode,
                    "the simulator's episode id (0: unknown, e.g. a real camera); for misuse "
                    "checks only")
      .def_readonly("step", &Observation::step, "the step index in its episode (-1: unknown)")
      .def("__eq__",
           [](const Observation& a, py::object other) {
             // what was seen, not where it came from (episode and step are left out)
             if (!py::isinstance<Observation>(other)) return false;
             const Observation& b = other.cast<const Observation&>();
             return a.width() == b.width() && a.height() == b.height() &&
                    a.blade_thickness == b.blade_thickness && a.reveal == b.reveal &&
                    a.depth == b.depth && a.labels == b.labels && a.target_mask == b.target_mask;
           })
      // pickles (gymnasium's async vector envs send infos between processes); a copy is a
      // new, independent observation
      .def(py::pickle(&observation_state, &observation_from_state))
      .def("__repr__", [](const Observation& o) {
        return "Observation(" + std::to_string(o.width()) + "x" + std::to_string(o.height()) +
               ", episode " + std::to_string(o.episode) + ", step " + std::to_string(o.step) + ")";
      });
}

void bind_push_action(py::module_& m) {
  py::class_<PushAction>(m, "PushAction",
                         "a lateral push of one observed object: the object's label in the "
                         "observation, the blade's side and the signed push distance along the "
                         "shelf's x axis (m)")
      .def(py::init<>(), "an empty push (label 0: no object; Env.step refuses it)")
      .def(py::init([](py::object label, py::object distance, py::object side) {
             PushAction a;
             a.label = label_arg(label);
             a.distance = real_arg(distance, "PushAction.distance");
             a.side = side_arg(side);
             return a;
           }),
           py::arg("label"), py::arg("distance"), py::arg("side") = 0,
           "label: the object's label in the observation (1..255); distance: signed, finite "
           "(m); side: -1 blade at the left edge (pushes +x), +1 right edge, 0 unspecified")
      .def_property(
          "label", [](const PushAction& a) { return static_cast<int>(a.label); },
          [](PushAction& a, py::object v) { a.label = label_arg(v); },
          "the pushed object's label in the observation (0..255; 0 = no object)")
      .def_property(
          "side", [](const PushAction& a) { return a.side; },
          [](PushAction& a, py::object v) { a.side = side_arg(v); },
          "-1: blade at the mask's left edge (pushes +x); +1: right edge (pushes -x)")
      .def_property(
          "distance", [](const PushAction& a) { return a.distance; },
          [](PushAction& a, py::object v) { a.distance = real_arg(v, "PushAction.distance"); },
          "signed push distance along the shelf's x axis (m), finite")
      .def_property(
          "pixel_shift", [](const PushAction& a) { return a.pixel_shift; },
          [](PushAction& a, py::object v) { a.pixel_shift = int_arg(v, "PushAction.pixel_shift"); },
          "predicted shift of the object's mask in the image (pixels)")
      .def_property_readonly(
          "q_shelf", [](const PushAction& a) { return triple(a.q_shelf); },
          "blade start point in the shelf frame (m)")
      .def_property_readonly(
          "q_camera", [](const PushAction& a) { return triple(a.q_camera); },
          "blade start point in the camera frame (m)")
      .def("__eq__",
           [](const PushAction& a, py::object b) {
             return py::isinstance<PushAction>(b) && same(a, b.cast<const PushAction&>());
           })
      .def("__ne__",
           [](const PushAction& a, py::object b) {
             return !(py::isinstance<PushAction>(b) && same(a, b.cast<const PushAction&>()));
           })
      .def(py::pickle(&action_state, &action_from_state))
      .def("__repr__", [](const PushAction& a) {
        return "PushAction(label=" + std::to_string(a.label) +
               ", distance=" + py::repr(py::float_(a.distance)).cast<std::string>() +
               ", side=" + std::to_string(a.side) + ")";
      });
}

uint8_t onto_arg(py::handle v) {
  return static_cast<uint8_t>(int_arg(v, "PickPlaceAction.onto", 0, 255));
}

void bind_pick_place_action(py::module_& m) {
  py::class_<PickPlaceAction>(m, "PickPlaceAction",
                              "the suction tool's pick-and-place of one observed object: its "
                              "label in the observation, a translation (dx, dz) in the floor "
                              "plane (m; its yaw kept) and the label of the object to set it on "
                              "(0: the floor)")
      .def(py::init<>(), "an empty pick-and-place (label 0: no object; Env.step refuses it)")
      .def(py::init([](py::object label, py::object dx, py::object dz, py::object onto) {
             PickPlaceAction a;
             a.label = static_cast<uint8_t>(int_arg(label, "PickPlaceAction.label", 0, 255));
             a.dx = real_arg(dx, "PickPlaceAction.dx");
             a.dz = real_arg(dz, "PickPlaceAction.dz");
             a.onto = onto_arg(onto);
             return a;
           }),
           py::arg("label"), py::arg("dx"), py::arg("dz"), py::arg("onto") = 0,
           "label: the picked object's label in the observation (1..255); dx, dz: finite (m); "
           "onto: the new support's label, 0 for the floor")
      .def_property(
          "label", [](const PickPlaceAction& a) { return static_cast<int>(a.label); },
          [](PickPlaceAction& a, py::object v) {
            a.label = static_cast<uint8_t>(int_arg(v, "PickPlaceAction.label", 0, 255));
          },
          "the picked object's label in the observation (0..255; 0 = no object)")
      .def_property(
          "dx", [](const PickPlaceAction& a) { return a.dx; },
          [](PickPlaceAction& a, py::object v) { a.dx = real_arg(v, "PickPlaceAction.dx"); },
          "translation along the shelf's x axis (m), finite")
      .def_property(
          "dz", [](const PickPlaceAction& a) { return a.dz; },
          [](PickPlaceAction& a, py::object v) { a.dz = real_arg(v, "PickPlaceAction.dz"); },
          "translation along the shelf's z axis (m), finite")
      .def_property(
          "onto", [](const PickPlaceAction& a) { return static_cast<int>(a.onto); },
          [](PickPlaceAction& a, py::object v) { a.onto = onto_arg(v); },
          "the new support's label in the observation (0: the floor)")
      .def("__eq__",
           [](const PickPlaceAction& a, py::object b) {
             if (!py::isinstance<PickPlaceAction>(b)) return false;
             const PickPlaceAction& c = b.cast<const PickPlaceAction&>();
             return a.label == c.label && a.dx == c.dx && a.dz == c.dz && a.onto == c.onto;
           })
      .def(py::pickle(
          [](const PickPlaceAction& a) { return py::make_tuple(a.label, a.dx, a.dz, a.onto); },
          [](const py::tuple& t) {
            if (t.size() != 4) throw Error("PickPlaceAction: a pickled state has 4 fields");
            PickPlaceAction a;
            a.label = static_cast<uint8_t>(int_arg(t[0], "PickPlaceAction.label", 0, 255));
            a.dx = real_arg(t[1], "PickPlaceAction.dx");
            a.dz = real_arg(t[2], "PickPlaceAction.dz");
            a.onto = onto_arg(t[3]);
            return a;
          }))
      .def("__repr__", [](const PickPlaceAction& a) {
        return "PickPlaceAction(label=" + std::to_string(a.label) +
               ", dx=" + py::repr(py::float_(a.dx)).cast<std::string>() +
               ", dz=" + py::repr(py::float_(a.dz)).cast<std::string>() +
               ", onto=" + std::to_string(a.onto) + ")";
      });
}

}  // namespace

void py_bind_types(py::module_& m) {
  bind_observation(m);
  bind_push_action(m);
  bind_pick_place_action(m);
}

}  // namespace laxray
