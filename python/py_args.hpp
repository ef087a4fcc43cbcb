#pragma once
// Strict conversions of Python arguments: a wrong type is a TypeError and a bad value a
// laxray.Error (ValueError), each naming the argument ("Env.reset: seed must be ..."), never a
// silent wrap (-5 -> 2**64-5), truncation (1.99 -> 1) or parse ("7" -> 7). And a guard that
// refuses two threads using one object at once.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "laxray/base/options.hpp"

namespace laxray {

// a Python int (or NumPy integer; not bool, float or str) in [lo, hi]
int64_t int_arg(pybind11::handle v, const std::string& name, int64_t lo, int64_t hi);
int int_arg(pybind11::handle v, const std::string& name, int lo = INT32_MIN, int hi = INT32_MAX);
// a Python int in [0, 2**64)
uint64_t seed_arg(pybind11::handle v, const std::string& name);
// a finite real (int or float; not bool or str)
double real_arg(pybind11::handle v, const std::string& name);
// a str
std::string str_arg(pybind11::handle v, const std::string& name);
// a bool or np.bool_ (not an int)
bool flag_arg(pybind11::handle v, const std::string& name);

// an occluder count's bounds: the generator's row's (engine/generator.cpp), one range for the
// bench, the envs and scene_seed
std::pair<int, int> occluder_bounds();

// an option's value of the spec's kind (a bool, an int, a number, a seed, a str or a list of
// ints), its range checked; `name` is the error's subject
OptionValue option_arg(const OptionSpec& spec, pybind11::handle v, const std::string& name);
// apply the keys of a dict through `table` (a str key each; errors name `path`.key), then the
// table's invariants
template <class S>
void apply_options_dict(const OptionTable<S>& table, S& s, pybind11::handle d,
                        const std::string& path, const std::string& what) {
  if (!pybind11::isinstance<pybind11::dict>(d))
    throw pybind11::type_error(path + " must be a dict of options");
  for (auto item : pybind11::reinterpret_borrow<pybind11::dict>(d)) {
    const std::string key = str_arg(item.first, path + "'s keys");
    const auto& row = table.row(key, path, what);
    table.set(s, key, option_arg(row.spec, item.second, path + "." + key), path, what);
  }
  table.check_invariants(s, path);
}

// a 1-D integer array (list or NumPy; not bool, float or str) of exactly n entries
std::vector<uint64_t> seeds_array(pybind11::handle v, size_t n, const std::string& name);
std::vector<int> int_array(pybind11::handle v, size_t n, const std::string& name, int lo, int hi);
// a 1-D mask of n entries: bool, or integers that are all 0 or 1
std::vector<uint8_t> mask_array(pybind11::handle v, size_t n, const std::string& name);

// Before a call that runs `threads` OpenMP threads (0: the OpenMP default): GNU libgomp cannot
// start threads in a child forked after its parent ran a parallel region (the child would hang
// for good), so in such a child a threaded call raises laxray.Error naming `who` and the way
// out; one thread is always allowed. Notes, in the parent, that threads may have started.
void before_threads(int threads, const std::string& who);

// Claims `objects` for the calling thread while it lives: a second thread calling into one of
// them meanwhile gets a laxray.Error naming `what` (an Env, a BatchEnv and its envs, a policy
// and its perception are one search each, never shared by threads).
class InUse {
 public:
  InUse(std::vector<const void*> objects, const std::string& what);
  ~InUse();
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

 private:
  std::vector<const void*> objects_;
};

}  // namespace laxray
