#pragma once
// One table per options struct: each option's key, its member, its allowed values and its doc.
// Every reader (scenario JSON: io/options_json.hpp; Python keywords; `--set section.key=value`),
// every writer (a result's config), the validation and the documentation (`laxray options`,
// docs/options.md) go through the table, so adding an option is one row plus its use
// (docs/architecture.md, "Adding an option").
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/base/observation.hpp"

namespace laxray {

enum class OptionKind { kFlag, kInt, kReal, kSeed, kChoice, kText, kIntList };

// an option's value as the parsers hand it over and the writers read it (the member of its kind)
struct OptionValue {
  bool flag = false;              // kFlag
  int64_t integer = 0;            // kInt
  double real = 0;                // kReal
  uint64_t seed = 0;              // kSeed
  std::string text;               // kChoice, kText
  std::vector<int64_t> integers;  // kIntList
};

// the allowed values of a number: lo..hi, either end open or closed; infinite ends are unbounded
struct OptionRange {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const;
  // "in (0, 1]", ">= 0", "< 5": what OptionSpec::allowed() says after the kind
  std::string text() const;
};
OptionRange closed(double lo, double hi);       // [lo, hi]
OptionRange open_closed(double lo, double hi);  // (lo, hi]
OptionRange open_range(double lo, double hi);   // (lo, hi)
OptionRange at_least(double lo);                // [lo, inf), finite
OptionRange above(double lo);                   // (lo, inf), finite

struct OptionSpec {
  std::string key;
  OptionKind kind = OptionKind::kReal;
  OptionRange range;                 // kInt, kReal; kIntList: each element's
  std::vector<std::string> choices;  // kChoice
  std::string doc;
  // "an integer in [1, 256]", "a number in (0, 1]", "true or false", "a non-negative integer",
  // "one of \"paper\", \"normalised\"", "a list of integers in [0, 200]"
  std::string allowed() const;
  // throws Error("<path> must be <allowed> (got <value>)") when `v` is not allowed
  void check(const OptionValue& v, const std::string& path) const;
  // the value as a scenario file writes it (strings quoted)
  std::string format(const OptionValue& v) const;
};

// a documented option: the table's rows with their default values, for `laxray options`
struct OptionDoc {
  std::string key, default_value, allowed, doc;
};

template <class S>
class OptionTable {
 public:
  struct Row {
    OptionSpec spec;
    std::function<OptionValue(const S&)> get;
    std::function<void(S&, const OptionValue&)> set;
  };
  using Invariant = std::function<void(const S&, const std::string& path)>;

  // integral members (int, long, ...): an integer in `range`
  template <class T>
  OptionTable& integer(const char* key, T S::*member, OptionRange range, std::string doc) {
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "an integral member");
    return add(
        key, OptionKind::kInt, range, std::move(doc), member,
        [](const T& x, OptionValue& v) { v.integer = static_cast<int64_t>(x); },
        [](const OptionValue& v) { return static_cast<T>(v.integer); });
  }
  // a list of integers (std::vector of an integral type): each element in `range`
  template <class T>
  OptionTable& integers(const char* key, std::vector<T> S::*member, OptionRange range,
                        std::string doc) {
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "an integral element");
    return add(
        key, OptionKind::kIntList, range, std::move(doc), member,
        [](const std::vector<T>& x, OptionValue& v) { v.integers.assign(x.begin(), x.end()); },
        [](const OptionValue& v) { return std::vector<T>(v.integers.begin(), v.integers.end()); });
  }
  OptionTable& real(const char* key, double S::*member, OptionRange range, std::string doc) {
    return add(
        key, OptionKind::kReal, range, std::move(doc), member,
        [](const double& x, OptionValue& v) { v.real = x; },
        [](const OptionValue& v) { return v.real; });
  }
  OptionTable& flag(const char* key, bool S::*member, std::string doc) {
    return add(
        key, OptionKind::kFlag, {}, std::move(doc), member,
        [](const bool& x, OptionValue& v) { v.flag = x; },
        [](const OptionValue& v) { return v.flag; });
  }
  OptionTable& seed(const char* key, uint64_t S::*member, std::string doc) {
    return add(
        key, OptionKind::kSeed, {}, std::move(doc), member,
        [](const uint64_t& x, OptionValue& v) { v.seed = x; },
        [](const OptionValue& v) { return v.seed; });
  }
  // a free string member (a file path)
  OptionTable& text(const char* key, std::string S::*member, std::string doc) {
    return add(
        key, OptionKind::kText, {}, std::move(doc), member,
        [](const std::string& x, OptionValue& v) { v.text = x; },
        [](const OptionValue& v) { return v.text; });
  }
  // a string member restricted to `names`
  OptionTable& choice(const char* key, std::string S::*member, std::vector<std::string> names,
                      std::string doc) {
    add(
        key, OptionKind::kChoice, {}, std::move(doc), member,
        [](const std::string& x, OptionValue& v) { v.text = x; },
        [](const OptionValue& v) { return v.text; });
    rows_.back().spec.choices = std::move(names);
    return *this;
  }
  // an enum member named by strings (names[i] <-> values[i])
  template <class E>
  OptionTable& choice(const char* key, E S::*member, std::vector<std::pair<const char*, E>> names,
                      std::string doc) {
    add(
        key, OptionKind::kChoice, {}, std::move(doc), member,
        [names](const E& x, OptionValue& v) {
          for (const auto& n : names)
            if (n.second == x) v.text = n.first;
        },
        [names](const OptionValue& v) {
          for (const auto& n : names)
            if (v.text == n.first) return n.second;
          return names.front().second;  // unreachable: set() checks the name first
        });
    for (const auto& n : names) rows_.back().spec.choices.push_back(n.first);
    return *this;
  }
  // a table of `inner`'s rows reached through `member` (a section over a bigger struct)
  template <class T>
  static OptionTable of(T S::*member, const OptionTable<T>& inner) {
    OptionTable t;
    t.include(member, inner);
    return t;
  }
  // every row and invariant of `inner`, reached through `member` (one type for one concept:
  // the object prior of the generator and of belief, the pose grid of the bench and of plan)
  template <class T>
  OptionTable& include(T S::*member, const OptionTable<T>& inner) {
    for (const typename OptionTable<T>::Row& in : inner.rows()) {
      Row r{in.spec, nullptr, nullptr};
      auto get = in.get;
      auto set = in.set;
      r.get = [member, get](const S& s) { return get(s.*member); };
      r.set = [member, set](S& s, const OptionValue& v) { set(s.*member, v); };
      rows_.push_back(std::move(r));
    }
    for (const typename OptionTable<T>::Invariant& f : inner.invariants())
      invariants_.push_back([member, f](const S& s, const std::string& p) { f(s.*member, p); });
    return *this;
  }
  // a rule between options (min <= max): throws Error naming `path` and the keys
  OptionTable& invariant(Invariant f) {
    invariants_.push_back(std::move(f));
    return *this;
  }

  const std::vector<Row>& rows() const { return rows_; }
  const std::vector<Invariant>& invariants() const { return invariants_; }
  const Row* find(const std::string& key) const {
    for (const Row& r : rows_)
      if (r.spec.key == key) return &r;
    return nullptr;
  }
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const Row& r : rows_) k.push_back(r.spec.key);
    return k;
  }
  // the row of `key`; Error("<path>: unknown <what> key \"k\" (known: ...)") otherwise
  const Row& row(const std::string& key, const std::string& path, const std::string& what) const {
    if (const Row* r = find(key)) return *r;
    std::string known;
    for (const Row& r : rows_) known += (known.empty() ? "" : ", ") + r.spec.key;
    throw Error(path + ": unknown " + what + " key \"" + key + "\" (known: " + known + ")");
  }
  // check `v` against the row of `key` (naming `path`.`key`) and set it
  void set(S& s, const std::string& key, const OptionValue& v, const std::string& path,
           const std::string& what) const {
    const Row& r = row(key, path, what);
    r.spec.check(v, path + "." + key);
    r.set(s, v);
  }
  // every option in its range and every invariant (errors name `path`.`key`)
  void validate(const S& s, const std::string& path) const {
    for (const Row& r : rows_) r.spec.check(r.get(s), path + "." + r.spec.key);
    check_invariants(s, path);
  }
  void check_invariants(const S& s, const std::string& path) const {
    for (const Invariant& f : invariants_) f(s, path);
  }
  // the documented rows, defaults read from `defaults`
  std::vector<OptionDoc> docs(const S& defaults = S{}) const {
    std::vector<OptionDoc> d;
    for (const Row& r : rows_)
      d.push_back({r.spec.key, r.spec.format(r.get(defaults)), r.spec.allowed(), r.spec.doc});
    return d;
  }

 private:
  // a row for `member`: `to` writes its value into an OptionValue, `from` reads one back
  template <class T, class To, class From>
  OptionTable& add(const char* key, OptionKind kind, OptionRange range, std::string doc,
                   T S::*member, To to, From from) {
    Row r;
    r.spec.key = key;
    r.spec.kind = kind;
    r.spec.range = range;
    r.spec.doc = std::move(doc);
    r.get = [member, to](const S& s) {
      OptionValue v;
      to(s.*member, v);
      return v;
    };
    r.set = [member, from](S& s, const OptionValue& v) { s.*member = from(v); };
    rows_.push_back(std::move(r));
    return *this;
  }
  std::vector<Row> rows_;
  std::vector<Invariant> invariants_;
};

// `lo` <= `hi` (both named, prefixed by `path`), for min/max pairs
void check_ordered(double lo, double hi, const std::string& path, const char* lo_key,
                   const char* hi_key);

}  // namespace laxray
