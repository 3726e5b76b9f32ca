#pragma once
/// \file json_util.h
/// Strict JSON reading helpers shared by the config readers: every error names the key path.

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <string>

namespace rfeps::config::json_util {

using nlohmann::json;
using KeyHandlers = std::map<std::string, std::function<void(const json&, const std::string&)>>;

[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw InvalidInputError(path + ": " + what);
}
inline double get_number(const json& v, const std::string& path) {
  if (!v.is_number()) fail(path, "expected a number");
  return v.get<double>();
}
inline long long get_integer(const json& v, const std::string& path, long long lo, long long hi) {
  if (!v.is_number_integer()) fail(path, "expected an integer");
  const auto x = v.get<long long>();
  if (x < lo || x > hi) fail(path, "integer out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}
inline bool get_bool(const json& v, const std::string& path) {
  if (!v.is_boolean()) fail(path, "expected true or false");
  return v.get<bool>();
}
inline std::string get_string(const json& v, const std::string& path) {
  if (!v.is_string()) fail(path, "expected a string");
  return v.get<std::string>();
}
/// Calls the handler of every key of the object `j`; unknown keys are errors listing the known ones.
inline void apply(const json& j, const std::string& path, const KeyHandlers& keys) {
  if (!j.is_object()) fail(path, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string sub = path + "." + it.key();
    const auto k = keys.find(it.key());
    if (k == keys.end()) {
      std::string known;
      for (const auto& entry : keys) known += (known.empty() ? "" : ", ") + entry.first;
      fail(sub, "unknown key (known: " + known + ")");
    }
    k->second(it.value(), sub);
  }
}

}  // namespace rfeps::config::json_util
