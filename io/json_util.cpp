#include "laxray/io/json_util.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "laxray/base/error.hpp"

namespace laxray {

Json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), path);
}

Json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(source + ": malformed JSON at byte " + std::to_string(e.byte));
  } catch (const Json::exception& e) {
    // e.g. a number too large for a double (1e400)
    throw Error(source + ": unreadable JSON (" + std::string(e.what()) + ")");
  }
}

const Json& require_key(const Json& obj, const char* key, const std::string& path) {
  if (!obj.is_object()) throw Error(path + " must be a JSON object");
  auto it = obj.find(key);
  if (it == obj.end()) throw Error("missing key " + path + "." + key);
  return *it;
}

double as_number(const Json& v, const std::string& path) {
  if (!v.is_number()) throw Error(path + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(path + " must be finite");
  return d;
}

double get_number(const Json& obj, const char* key, const std::string& path) {
  return as_number(require_key(obj, key, path), path + "." + key);
}

double get_number_or(const Json& obj, const char* key, const std::string& path, double fallback) {
  if (!obj.is_object()) throw Error(path + " must be a JSON object");
  return obj.contains(key) ? get_number(obj, key, path) : fallback;
}

int get_int(const Json& obj, const char* key, const std::string& path) {
  const Json& v = require_key(obj, key, path);
  if (!v.is_number_integer()) throw Error(path + "." + key + " must be an integer");
  const auto i = v.get<int64_t>();
  if (i < -1000000000 || i > 1000000000) throw Error(path + "." + key + " is out of range");
  return static_cast<int>(i);
}

int get_int_or(const Json& obj, const char* key, const std::string& path, int fallback) {
  if (!obj.is_object()) throw Error(path + " must be a JSON object");
  return obj.contains(key) ? get_int(obj, key, path) : fallback;
}

std::string get_string(const Json& obj, const char* key, const std::string& path) {
  const Json& v = require_key(obj, key, path);
  if (!v.is_string()) throw Error(path + "." + key + " must be a string");
  return v.get<std::string>();
}

bool get_bool_or(const Json& obj, const char* key, const std::string& path, bool fallback) {
  if (!obj.contains(key)) return fallback;
  const Json& v = obj[key];
  if (!v.is_boolean()) throw Error(path + "." + key + " must be true or false");
  return v.get<bool>();
}

void check_keys(const Json& j, const std::set<std::string>& known, const std::string& path,
                const char* what) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  const std::string kind = what ? std::string("unknown ") + what + " key" : "unknown key";
  for (auto& [key, v] : j.items())
    if (!known.count(key)) throw Error(path + ": " + kind + " \"" + key + "\"");
}

}  // namespace laxray
