#pragma once
/// \file errors.h
/// Exception types. They derive from std types so callers may catch std::exception.

#include <stdexcept>
#include <string>

namespace rfeps {

/// Bad input data or bad parameters (wrong sizes, NaN, out-of-range values, malformed files).
class InvalidInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file could not be opened, read or written.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A long computation was stopped because its ProgressCallback returned false (core/log.h).
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rfeps
