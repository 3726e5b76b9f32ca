#include "batch/json_check.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace rfeps::batch {

using nlohmann::json;

JsonPath JsonPath::operator/(const std::string& key) const {
  return JsonPath(source_, path_.empty() ? key : path_ + "." + key);
}

JsonPath JsonPath::operator[](std::size_t i) const {
  return JsonPath(source_, path_ + "[" + std::to_string(i) + "]");
}

std::string JsonPath::message(const std::string& problem) const {
  return path_.empty() ? source_ + ": " + problem : source_ + ": " + path_ + ": " + problem;
}

void JsonPath::fail(const std::string& problem) const { throw InvalidInputError(message(problem)); }

json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InvalidInputError(source + ": invalid JSON: " + e.what());
  }
}

json read_json_file(const std::string& path) { return parse_json_text(read_text_file(path), path); }

std::string json_type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

void require_object(const json& j, const JsonPath& at) {
  if (!j.is_object()) at.fail("expected an object, got " + json_type_name(j));
}

void require_object(const json& j, const JsonPath& at, std::initializer_list<const char*> allowed) {
  require_object(j, at);
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      (at / it.key()).fail("unknown key (allowed here: " + list + ")");
    }
  }
}

std::string get_string(const json& j, const JsonPath& at) {
  if (!j.is_string()) at.fail("expected a string, got " + json_type_name(j));
  return j.get<std::string>();
}

std::string get_nonempty_string(const json& j, const JsonPath& at) {
  std::string s = get_string(j, at);
  if (s.empty()) at.fail("must not be empty");
  return s;
}

double get_number(const json& j, const JsonPath& at) {
  if (!j.is_number()) at.fail("expected a number, got " + json_type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) at.fail("expected a finite number");
  return v;
}

std::uint64_t get_uint(const json& j, const JsonPath& at) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer()) {
    if (j.get<std::int64_t>() < 0) at.fail("expected a non-negative integer, got " + j.dump());
    return static_cast<std::uint64_t>(j.get<std::int64_t>());
  }
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (v >= 0 && v < 1.8e19 && std::floor(v) == v) return static_cast<std::uint64_t>(v);
    at.fail("expected a non-negative integer, got " + j.dump());
  }
  at.fail("expected a non-negative integer, got " + json_type_name(j));
}

const json& get_nonempty_array(const json& j, const JsonPath& at) {
  if (!j.is_array()) at.fail("expected an array, got " + json_type_name(j));
  if (j.empty()) at.fail("empty list");
  return j;
}

void require_folder_name(const std::string& name, const JsonPath& at) {
  if (name.empty()) at.fail("must not be empty");
  if (name.size() > 100) at.fail("'" + name + "' is longer than 100 characters");
  if (name[0] == '.') at.fail("'" + name + "' must not start with '.'");
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '=' || c == '+' || c == '-';
    if (!ok)
      at.fail("'" + name +
              "' is not usable as a folder name (allowed: letters, digits and . _ = + -)");
  }
}

std::string format_number(double v) {
  if (v == 0) return "0";
  char buf[64];
  int prec = 1;
  for (; prec < 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  // %g switches to an exponent when the integer part has more digits than the precision
  // (20 -> "2e+01"); widen the precision to print such numbers plainly.
  const double a = std::fabs(v);
  if (a >= 10 && a < 1e17) prec = std::max(prec, static_cast<int>(std::floor(std::log10(a))) + 1);
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}

}  // namespace rfeps::batch
