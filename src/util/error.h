// Error hierarchy of the eogs library. The library reports every failure by throwing one of
// these; apps/ maps them to exit codes (ConfigError and InputError -> 2, the rest -> 1).
// Messages follow "<where>: <what>; <expected or remedy> (<field>=<value>) [<file>]".
#pragma once

#include <stdexcept>
#include <string>

namespace eogs {

// Base of every eogs exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad user input in a configuration or on the command line: wrong value, unknown key, etc.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// Bad input data: unreadable or malformed file, missing RPC, NaN coefficients, views that do
// not overlap. Like ConfigError it is the user's to fix (exit code 2).
class InputError : public Error {
 public:
  using Error::Error;
};

// I/O failure that is not the input's fault: cannot write the output, disk full.
class IoError : public Error {
 public:
  using Error::Error;
};

// Numerical failure: singular fit, divergence, NaN loss.
class NumericError : public Error {
 public:
  using Error::Error;
};

// Broken internal invariant (a bug). Thrown by EOGS_CHECK.
class InternalError : public Error {
 public:
  using Error::Error;
};

}  // namespace eogs
