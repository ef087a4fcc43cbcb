#include "py_args.hpp"

#include <omp.h>
#include <pthread.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "laxray/base/error.hpp"
#include "laxray/engine/generator.hpp"

namespace py = pybind11;

namespace laxray {

namespace {

std::string type_name(py::handle v) {
  return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>();
}

// how a value reads in an error message
std::string text_of(py::handle v) {
  return py::repr(v).cast<std::string>();
}

// NumPy's scalar types, looked up once (NumPy is a requirement of the package)
const py::object& numpy_type(const char* name) {
  static std::mutex mutex;
  static std::unordered_map<std::string, py::object>* types =
      new std::unordered_map<std::string, py::object>();
  std::lock_guard<std::mutex> lock(mutex);
  auto it = types->find(name);
  if (it == types->end()) it = types->emplace(name, py::module_::import("numpy").attr(name)).first;
  return it->second;
}

// bool and np.bool_ are flags, never counts, labels or distances
bool is_bool(py::handle v) {
  return PyBool_Check(v.ptr()) || py::isinstance(v, numpy_type("bool_"));
}

bool is_integer(py::handle v) {
  return !is_bool(v) && PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr());
}

// a Python float, a NumPy floating scalar (float32 included) or an integer
bool is_real(py::handle v) {
  return !is_bool(v) && (PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) ||
                         py::isinstance(v, numpy_type("floating")));
}

// the value as a Python int (NumPy integers included)
py::int_ as_int(py::handle v, const std::string& name) {
  if (!is_integer(v)) throw py::type_error(name + " must be an integer, not " + type_name(v));
  return py::reinterpret_steal<py::int_>(PyNumber_Index(v.ptr()));
}

// the array's entries as Python ints, after checking its shape and that its dtype is integer
py::array integer_array(py::handle v, size_t n, const std::string& name, bool allow_bool) {
  py::array a = py::array::ensure(v);
  if (!a) throw py::type_error(name + " must be an array of " + std::to_string(n) + " integers");
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n)
    throw Error(name + " must be a 1-D array of " + std::to_string(n) + " entries (got shape " +
                text_of(a.attr("shape")) + ")");
  const char kind = a.dtype().kind();
  if (!(kind == 'i' || kind == 'u' || (allow_bool && kind == 'b')))
    throw py::type_error(name + " must hold integers, not " +
                         py::str(a.dtype().attr("name")).cast<std::string>() +
                         (n ? " values" : ""));
  return a;
}

std::mutex busy_mutex;
std::unordered_set<const void*> busy;

}  // namespace

int64_t int_arg(py::handle v, const std::string& name, int64_t lo, int64_t hi) {
  const py::int_ i = as_int(v, name);
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0 || x < lo || x > hi)
    throw Error(name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "] (got " + text_of(i) + ")");
  return x;
}

int int_arg(py::handle v, const std::string& name, int lo, int hi) {
  return static_cast<int>(int_arg(v, name, static_cast<int64_t>(lo), static_cast<int64_t>(hi)));
}

uint64_t seed_arg(py::handle v, const std::string& name) {
  const py::int_ i = as_int(v, name);
  if (PyObject_RichCompareBool(i.ptr(), py::int_(0).ptr(), Py_LT) == 1)
    throw Error(name + " must be in [0, 2**64) (got " + text_of(i) + ")");
  const unsigned long long x = PyLong_AsUnsignedLongLong(i.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw Error(name + " must be in [0, 2**64) (got " + text_of(i) + ")");
  }
  return x;
}

double real_arg(py::handle v, const std::string& name) {
  if (!is_real(v)) throw py::type_error(name + " must be a number, not " + type_name(v));
  const double x = PyFloat_AsDouble(v.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw Error(name + " is out of the range of a double");
  }
  if (!std::isfinite(x)) throw Error(name + " must be finite (got " + std::to_string(x) + ")");
  return x;
}

std::string str_arg(py::handle v, const std::string& name) {
  if (!PyUnicode_Check(v.ptr())) throw py::type_error(name + " must be a str, not " + type_name(v));
  return v.cast<std::string>();
}

bool flag_arg(py::handle v, const std::string& name) {
  if (!is_bool(v)) throw py::type_error(name + " must be True or False, not " + type_name(v));
  return PyObject_IsTrue(v.ptr()) == 1;
}

std::pair<int, int> occluder_bounds() {
  const OptionRange& r =
      generator_option_table().row("occluders", "generator", "generator").spec.range;
  return {static_cast<int>(r.lo), static_cast<int>(r.hi)};
}

OptionValue option_arg(const OptionSpec& spec, py::handle v, const std::string& name) {
  OptionValue o;
  switch (spec.kind) {
    case OptionKind::kFlag:
      o.flag = flag_arg(v, name);
      break;
    case OptionKind::kInt:
      o.integer = int_arg(v, name, INT64_MIN, INT64_MAX);
      break;
    case OptionKind::kReal:
      o.real = real_arg(v, name);
      break;
    case OptionKind::kSeed:
      o.seed = seed_arg(v, name);
      break;
    case OptionKind::kChoice:
    case OptionKind::kText:
      o.text = str_arg(v, name);
      break;
    case OptionKind::kIntList: {
      // a list, a tuple or an array of integers; a str is a sequence too, never this
      if (py::isinstance<py::str>(v) || !py::isinstance<py::sequence>(v))
        throw py::type_error(name + " must be a list of integers, not " + type_name(v));
      size_t k = 0;
      for (py::handle x : v)
        o.integers.push_back(
            int_arg(x, name + "[" + std::to_string(k++) + "]", INT64_MIN, INT64_MAX));
      break;
    }
  }
  spec.check(o, name);
  return o;
}

std::vector<uint64_t> seeds_array(py::handle v, size_t n, const std::string& name) {
  const py::array a = integer_array(v, n, name, false);
  std::vector<uint64_t> out(n);
  for (size_t k = 0; k < n; ++k)
    out[k] = seed_arg(a.attr("item")(k), name + "[" + std::to_string(k) + "]");
  return out;
}

std::vector<int> int_array(py::handle v, size_t n, const std::string& name, int lo, int hi) {
  const py::array a = integer_array(v, n, name, false);
  std::vector<int> out(n);
  for (size_t k = 0; k < n; ++k)
    out[k] = int_arg(a.attr("item")(k), name + "[" + std::to_string(k) + "]", lo, hi);
  return out;
}

std::vector<uint8_t> mask_array(py::handle v, size_t n, const std::string& name) {
  const py::array a = integer_array(v, n, name, true);
  std::vector<uint8_t> out(n);
  for (size_t k = 0; k < n; ++k) {
    const py::object x = a.attr("item")(k);
    if (PyBool_Check(x.ptr())) {
      out[k] = x.ptr() == Py_True;
      continue;
    }
    out[k] = static_cast<uint8_t>(int_arg(x, name + "[" + std::to_string(k) + "]", 0, 1));
  }
  return out;
}

namespace {
std::atomic<bool> threads_started{false};  // this process may have an OpenMP thread pool
std::atomic<bool> forked_after_threads{false};
void note_fork_in_child() {
  forked_after_threads = threads_started.load();
}
}  // namespace

void before_threads(int threads, const std::string& who) {
  static std::once_flag once;
  std::call_once(once, [] { pthread_atfork(nullptr, nullptr, &note_fork_in_child); });
  const int used = threads > 0 ? threads : omp_get_max_threads();
  if (used <= 1) return;
  if (forked_after_threads)
    throw Error(who +
                ": this process was forked after its parent ran threads, and OpenMP "
                "(GNU libgomp) cannot start threads in such a child: it would hang. Start "
                "workers with multiprocessing's 'spawn' or 'forkserver' method, or use "
                "threads=1 here");
  threads_started = true;
}

InUse::InUse(std::vector<const void*> objects, const std::string& what) {
  std::lock_guard<std::mutex> lock(busy_mutex);
  for (const void* p : objects)
    if (busy.count(p))
      throw Error(what + " is in use by another thread (one Env, BatchEnv or Policy per thread)");
  for (const void* p : objects)
    if (busy.insert(p).second) objects_.push_back(p);
}

InUse::~InUse() {
  std::lock_guard<std::mutex> lock(busy_mutex);
  for (const void* p : objects_) busy.erase(p);
}

}  // namespace laxray
