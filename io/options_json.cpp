// Option values from and to JSON (options_json.hpp).
#include "laxray/io/options_json.hpp"

namespace laxray {

namespace {

// an integer JSON value that an int64 holds (beyond it nlohmann keeps it unsigned: out of every
// range an option has)
bool integer_json(const Json& j) {
  return j.is_number_integer() &&
         !(j.is_number_unsigned() && j.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX));
}

}  // namespace

OptionValue option_value_from_json(const OptionSpec& spec, const Json& j, const std::string& path) {
  OptionValue v;
  const std::string must = path + " must be " + spec.allowed() + " (got " + j.dump() + ")";
  switch (spec.kind) {
    case OptionKind::kFlag:
      if (!j.is_boolean()) throw Error(must);
      v.flag = j.get<bool>();
      break;
    case OptionKind::kInt:
      if (!integer_json(j)) throw Error(must);
      v.integer = j.get<int64_t>();
      break;
    case OptionKind::kIntList:
      if (!j.is_array()) throw Error(must);
      for (const Json& x : j) {
        if (!integer_json(x)) throw Error(must);
        v.integers.push_back(x.get<int64_t>());
      }
      break;
    case OptionKind::kReal:
      if (!j.is_number()) throw Error(must);
      v.real = j.get<double>();
      break;
    case OptionKind::kSeed:
      if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<int64_t>() >= 0))
        throw Error(must);
      v.seed = j.get<uint64_t>();
      break;
    case OptionKind::kChoice:
    case OptionKind::kText:
      if (!j.is_string()) throw Error(must);
      v.text = j.get<std::string>();
      break;
  }
  return v;
}

Json option_value_to_json(const OptionSpec& spec, const OptionValue& v) {
  switch (spec.kind) {
    case OptionKind::kFlag:
      return v.flag;
    case OptionKind::kInt:
      return v.integer;
    case OptionKind::kReal:
      return v.real;
    case OptionKind::kSeed:
      return v.seed;
    case OptionKind::kChoice:
    case OptionKind::kText:
      return v.text;
    case OptionKind::kIntList:
      return v.integers;
  }
  return nullptr;
}

}  // namespace laxray
