#pragma once
/// \file json_check.h
/// Strict reading of JSON configuration files: every error names the file and the key path
/// (`configs/x.json: models[2].mesh: expected a string`). Used by the manifest and experiment
/// parsers of the batch module.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace rfeps::batch {

/// A position inside a JSON document: the file it came from and the key path to the value.
class JsonPath {
 public:
  JsonPath(std::string source, std::string path = {}) : source_(std::move(source)), path_(std::move(path)) {}
  /// Path of member `key` (`a.b`).
  JsonPath operator/(const std::string& key) const;
  /// Path of array element `i` (`a[3]`).
  JsonPath operator[](std::size_t i) const;
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  /// "source: path: message" (the path part is left out at the document root).
  std::string message(const std::string& problem) const;
  /// Throws InvalidInputError with message(problem).
  [[noreturn]] void fail(const std::string& problem) const;

 private:
  std::string source_;
  std::string path_;
};

/// Parses JSON text; a syntax error becomes an InvalidInputError naming `source`.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

/// Reads and parses a JSON file (IoError if unreadable, InvalidInputError on bad syntax).
nlohmann::json read_json_file(const std::string& path);

/// Name of the JSON type of `j` for error messages ("a string", "an array", ...).
std::string json_type_name(const nlohmann::json& j);

/// Requires `j` to be an object whose keys are all in `allowed`.
void require_object(const nlohmann::json& j, const JsonPath& at, std::initializer_list<const char*> allowed);
/// Requires `j` to be an object (any keys).
void require_object(const nlohmann::json& j, const JsonPath& at);

std::string get_string(const nlohmann::json& j, const JsonPath& at);
/// A non-empty string.
std::string get_nonempty_string(const nlohmann::json& j, const JsonPath& at);
double get_number(const nlohmann::json& j, const JsonPath& at);
/// A non-negative integer (a JSON number without fractional part).
std::uint64_t get_uint(const nlohmann::json& j, const JsonPath& at);
/// A non-empty array.
const nlohmann::json& get_nonempty_array(const nlohmann::json& j, const JsonPath& at);

/// Checks that `name` can be one folder name of a case id: 1..100 characters from
/// [A-Za-z0-9._=+-], not "." or "..", not starting with '.' . Fails at `at` otherwise.
void require_folder_name(const std::string& name, const JsonPath& at);

/// The shortest decimal text that reads back to exactly `v` ("0.1", "1", "0.0025", "1e-05").
std::string format_number(double v);

}  // namespace rfeps::batch
