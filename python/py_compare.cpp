// laxray.compare: the success-rate gate (bench/bench_compare.hpp), as `laxray compare` but
// returning the report JSON as a dict.
#include <pybind11/pybind11.h>

#include <string>

#include "bindings.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench_compare.hpp"
#include "py_args.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

// a path (str or os.PathLike), or a bench result as a dict (what laxray.bench returns)
struct Input {
  bool is_path = false;
  std::string path;
  Json json;
};

Input input_arg(py::handle v, const std::string& name) {
  Input in;
  if (py::isinstance<py::dict>(v)) {
    in.json = parse_json_text(py::module_::import("json").attr("dumps")(v).cast<std::string>(),
                              "compare: " + name);
    return in;
  }
  if (py::isinstance<py::str>(v) || py::hasattr(v, "__fspath__")) {
    in.is_path = true;
    in.path = py::module_::import("os").attr("fspath")(v).cast<std::string>();
    return in;
  }
  throw py::type_error("compare: " + name +
                       " must be a path (str or os.PathLike) or a bench result dict");
}

py::object compare(py::handle baseline, py::handle candidate, py::handle alpha, py::handle margin,
                   py::handle gate_cells) {
  const Input b = input_arg(baseline, "baseline"), c = input_arg(candidate, "candidate");
  CompareOptions opt;
  opt.alpha = real_arg(alpha, "compare: alpha");
  if (!margin.is_none()) {
    opt.margin = real_arg(margin, "compare: margin");
    if (opt.margin < 0) throw Error("compare: margin must be >= 0 points");
  }
  opt.gate_cells = flag_arg(gate_cells, "compare: gate_cells");
  Json report;
  {
    py::gil_scoped_release release;
    if (b.is_path && c.is_path) {
      report = compare_bench_files(b.path, c.path, opt);
    } else {
      const Json bj = b.is_path ? read_json_file(b.path) : b.json;
      const Json cj = c.is_path ? read_json_file(c.path) : c.json;
      report = compare_bench_results(bj, b.is_path ? b.path : "baseline", cj,
                                     c.is_path ? c.path : "candidate", opt);
    }
  }
  return py::module_::import("json").attr("loads")(report.dump());
}

std::string markdown(py::handle report) {
  if (!py::isinstance<py::dict>(report))
    throw py::type_error("compare_markdown: report must be the dict laxray.compare returns");
  const Json j = parse_json_text(
      py::module_::import("json").attr("dumps")(report).cast<std::string>(), "compare_markdown");
  if (j.value("format", Json()) != kCompareFormat)
    throw Error(std::string("compare_markdown: report is not a ") + kCompareFormat + " report");
  // a dict with the format but not the report's fields (or of other types) is bad input too
  try {
    return compare_markdown(j);
  } catch (const Json::exception& e) {
    throw Error(std::string("compare_markdown: report is not a whole laxray.compare report (") +
                e.what() + ")");
  }
}

}  // namespace

void py_bind_compare(py::module_& m) {
  m.def("compare", &compare, py::arg("baseline"), py::arg("candidate"), py::arg("alpha") = 0.05,
        py::arg("margin") = py::none(), py::arg("gate_cells") = false,
        "the success-rate gate, as `laxray compare`: pair two bench results (paths or the dicts "
        "laxray.bench returns) scene by scene and return the report JSON (a dict; its "
        "'regressed' is the gate's verdict). alpha: family-wise error rate (Holm); margin: "
        "non-inferiority margin in points; gate_cells: also fail on a cell. Bad input raises "
        "laxray.Error naming the file and key");
  m.def("compare_markdown", &markdown, py::arg("report"),
        "the Markdown of a laxray.compare report (as `laxray compare --markdown`)");
}

}  // namespace laxray
