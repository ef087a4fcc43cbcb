#pragma once
// Strict, field-naming accessors for nlohmann::json: every bad value becomes a laxray::Error
// that names the field path, never a crash or a silent default.
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace laxray {

using Json = nlohmann::json;

// parse a JSON file; the error names the file and the parser's position
Json read_json_file(const std::string& path);
// parse JSON text held in memory; errors as read_json_file's, prefixed by `source`
Json parse_json_text(const std::string& text, const std::string& source);

const Json& require_key(const Json& obj, const char* key, const std::string& path);
double get_number(const Json& obj, const char* key, const std::string& path);
double get_number_or(const Json& obj, const char* key, const std::string& path, double fallback);
int get_int(const Json& obj, const char* key, const std::string& path);
int get_int_or(const Json& obj, const char* key, const std::string& path, int fallback);
std::string get_string(const Json& obj, const char* key, const std::string& path);
bool get_bool_or(const Json& obj, const char* key, const std::string& path, bool fallback);
// `obj` must be an object whose keys are all in `known`; the error names the path and the key
// ("unknown key", or "unknown <what> key" when `what` is given)
void check_keys(const Json& obj, const std::set<std::string>& known, const std::string& path,
                const char* what = nullptr);
// a JSON number at a location (element of an array)
double as_number(const Json& value, const std::string& path);

}  // namespace laxray
