// The option tables' specs: allowed values, the one message form, formatting (options.hpp).
#include "laxray/base/options.hpp"

#include <cstdio>
#include <cstdlib>

namespace laxray {

bool OptionRange::contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  // an unbounded end still means a finite value
  return std::isfinite(v);
}

OptionRange closed(double lo, double hi) {
  return {lo, hi, false, false};
}
OptionRange open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}
OptionRange open_range(double lo, double hi) {
  return {lo, hi, true, true};
}
OptionRange at_least(double lo) {
  return {lo, INFINITY, false, true};
}
OptionRange above(double lo) {
  return {lo, INFINITY, true, true};
}

namespace {

// the shortest text that reads back as `v` (0.1, not 0.10000000000000001)
std::string number_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string range_text(const OptionRange& r) {
  if (std::isinf(r.hi)) return std::string(r.lo_open ? "> " : ">= ") + number_text(r.lo);
  if (std::isinf(r.lo)) return std::string(r.hi_open ? "< " : "<= ") + number_text(r.hi);
  return std::string("in ") + (r.lo_open ? "(" : "[") + number_text(r.lo) + ", " +
         number_text(r.hi) + (r.hi_open ? ")" : "]");
}

}  // namespace

std::string OptionRange::text() const {
  return range_text(*this);
}

std::string OptionSpec::allowed() const {
  switch (kind) {
    case OptionKind::kFlag:
      return "true or false";
    case OptionKind::kInt:
      return "an integer " + range.text();
    case OptionKind::kReal:
      return "a number " + range.text();
    case OptionKind::kSeed:
      return "a non-negative integer";
    case OptionKind::kText:
      return "a string";
    case OptionKind::kIntList:
      return "a list of integers " + range.text();
    case OptionKind::kChoice: {
      std::string s = "one of ";
      for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : "\"") + choices[i] + "\"";
      return s;
    }
  }
  return "";
}

std::string OptionSpec::format(const OptionValue& v) const {
  switch (kind) {
    case OptionKind::kFlag:
      return v.flag ? "true" : "false";
    case OptionKind::kInt:
      return std::to_string(v.integer);
    case OptionKind::kReal:
      return number_text(v.real);
    case OptionKind::kSeed:
      return std::to_string(v.seed);
    case OptionKind::kChoice:
    case OptionKind::kText:
      return "\"" + v.text + "\"";
    case OptionKind::kIntList: {
      std::string s = "[";
      for (size_t i = 0; i < v.integers.size(); ++i)
        s += (i ? ", " : "") + std::to_string(v.integers[i]);
      return s + "]";
    }
  }
  return "";
}

void OptionSpec::check(const OptionValue& v, const std::string& path) const {
  bool ok = true;
  if (kind == OptionKind::kInt) ok = range.contains(static_cast<double>(v.integer));
  if (kind == OptionKind::kReal) ok = range.contains(v.real);
  if (kind == OptionKind::kIntList)
    for (int64_t x : v.integers) ok &= range.contains(static_cast<double>(x));
  if (kind == OptionKind::kChoice) {
    ok = false;
    for (const std::string& c : choices) ok |= c == v.text;
  }
  if (!ok) throw Error(path + " must be " + allowed() + " (got " + format(v) + ")");
}

void check_ordered(double lo, double hi, const std::string& path, const char* lo_key,
                   const char* hi_key) {
  if (!(lo <= hi))
    throw Error(path + "." + lo_key + " must be <= " + path + "." + hi_key + " (got " +
                number_text(lo) + " > " + number_text(hi) + ")");
}

}  // namespace laxray
