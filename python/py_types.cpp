// Observation (images as NumPy views that keep the observation alive) and PushAction.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "base/action.hpp"
#include "base/observation.hpp"
#include "bindings.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// a (height x width) view of one of the observation's images; `self` owns the buffer
template <class T>
py::array image_view(const Observation& obs, const std::vector<T>& v, py::handle self) {
  const std::vector<py::ssize_t> shape = {obs.height(), obs.width()};
  py::array a = py::array_t<T>(shape, v.data(), self);
  // read-only: the observation is what was seen
  a.attr("flags").attr("writeable") = false;
  return a;
}

std::array<double, 3> triple(const double* v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

void py_bind_types(py::module_& m) {
  py::class_<Observation>(m, "Observation",
                          "what the robot sees: depth (m), occluder labels, target mask")
      .def_property_readonly("width", &Observation::width)
      .def_property_readonly("height", &Observation::height)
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
      .def_readonly("blade_thickness", &Observation::blade_thickness);

  py::class_<PushAction>(m, "PushAction", "a lateral push of one observed object")
      .def(py::init<>())
      .def(py::init([](int label, double distance, int side) {
             PushAction a;
             a.label = static_cast<uint8_t>(label);
             a.distance = distance;
             a.side = side;
             return a;
           }),
           py::arg("label"), py::arg("distance"), py::arg("side") = 0)
      .def_property(
          "label", [](const PushAction& a) { return static_cast<int>(a.label); },
          [](PushAction& a, int v) { a.label = static_cast<uint8_t>(v); })
      .def_readwrite("side", &PushAction::side)
      .def_readwrite("distance", &PushAction::distance)
      .def_readwrite("pixel_shift", &PushAction::pixel_shift)
      .def_property_readonly("q_shelf", [](const PushAction& a) { return triple(a.q_shelf); })
      .def_property_readonly("q_camera", [](const PushAction& a) { return triple(a.q_camera); })
      .def("__repr__", [](const PushAction& a) {
        return "PushAction(label=" + std::to_string(a.label) +
               ", distance=" + std::to_string(a.distance) + ", side=" + std::to_string(a.side) +
               ")";
      });
}

}  // namespace laxray
