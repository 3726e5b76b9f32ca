#pragma once
/// \file object_io.h
/// One list of keys for reading and writing a config section: a `visit(IO&, Params&)` template
/// calls number / integer / unsigned64 / boolean / enumeration / section on an ObjectReader
/// (strict: type errors and unknown keys name the key path) or on an ObjectWriter (builds the
/// JSON object with the same keys). Used by consolidation_json.cpp and reconstruction_json.cpp.

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace rfeps::config::detail {

using nlohmann::json;

// Reads the keys of one JSON object, remembering which were used, so that unknown keys can be
// reported with their full path.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw InvalidInputError(path_ + ": expected an object");
  }
  std::string key_path(const std::string& k) const { return path_ + "." + k; }

  void number(const std::string& k, double& v) {
    if (const json* x = find(k)) {
      if (!x->is_number()) throw InvalidInputError(key_path(k) + ": expected a number");
      v = x->get<double>();
    }
  }
  void integer(const std::string& k, int& v) {
    if (const json* x = find(k)) {
      if (!x->is_number_integer()) throw InvalidInputError(key_path(k) + ": expected an integer");
      const auto w = x->get<std::int64_t>();
      if (w < std::numeric_limits<int>::min() || w > std::numeric_limits<int>::max())
        throw InvalidInputError(key_path(k) + ": integer out of range");
      v = static_cast<int>(w);
    }
  }
  void unsigned64(const std::string& k, std::uint64_t& v) {
    if (const json* x = find(k)) {
      if (!x->is_number_unsigned() && !(x->is_number_integer() && x->get<std::int64_t>() >= 0))
        throw InvalidInputError(key_path(k) + ": expected a non-negative integer");
      v = x->get<std::uint64_t>();
    }
  }
  void boolean(const std::string& k, bool& v) {
    if (const json* x = find(k)) {
      if (!x->is_boolean()) throw InvalidInputError(key_path(k) + ": expected true or false");
      v = x->get<bool>();
    }
  }
  template <class E>
  void enumeration(const std::string& k, E& v, const std::vector<std::pair<std::string, E>>& names) {
    if (const json* x = find(k)) {
      std::string allowed;
      for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + ("\"" + n.first + "\"");
      if (!x->is_string()) throw InvalidInputError(key_path(k) + ": expected one of " + allowed);
      const std::string s = x->get<std::string>();
      for (const auto& n : names)
        if (n.first == s) {
          v = n.second;
          return;
        }
      throw InvalidInputError(key_path(k) + ": unknown value \"" + s + "\" (expected one of " + allowed + ")");
    }
  }
  /// Sub-object reader (nullptr result when the key is absent).
  const json* object(const std::string& k) { return find(k); }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) throw InvalidInputError(key_path(it.key()) + ": unknown key");
  }

 private:
  const json* find(const std::string& k) {
    auto it = j_.find(k);
    if (it == j_.end()) return nullptr;
    used_.insert(k);
    return &*it;
  }
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

// Writes the keys of one JSON object: the same calls as ObjectReader, so that one visit of the
// parameters both reads and writes them.
class ObjectWriter {
 public:
  void number(const std::string& k, const double& v) { j_[k] = v; }
  void integer(const std::string& k, const int& v) { j_[k] = v; }
  void unsigned64(const std::string& k, const std::uint64_t& v) { j_[k] = v; }
  void boolean(const std::string& k, const bool& v) { j_[k] = v; }
  template <class E>
  void enumeration(const std::string& k, const E& v, const std::vector<std::pair<std::string, E>>& names) {
    for (const auto& n : names)
      if (n.second == v) {
        j_[k] = n.first;
        return;
      }
    j_[k] = names.front().first;
  }
  json& value() { return j_; }

 private:
  json j_ = json::object();
};

// Runs `fn` on the sub-object `key` when present, then checks it for unknown keys.
template <class Fn>
inline void section(ObjectReader& parent, const std::string& key, Fn&& fn) {
  if (const json* j = parent.object(key)) {
    ObjectReader r(*j, parent.key_path(key));
    fn(r);
    r.finish();
  }
}

// Writes the sub-object `key` filled by `fn`.
template <class Fn>
inline void section(ObjectWriter& parent, const std::string& key, Fn&& fn) {
  ObjectWriter w;
  fn(w);
  parent.value()[key] = std::move(w.value());
}

// Re-throws a validate() error with the section path in front.
template <class P>
inline void validated(const P& p, const std::string& path) {
  try {
    p.validate();
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(path + ": " + e.what());
  }
}

}  // namespace rfeps::config::detail
