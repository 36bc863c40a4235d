#pragma once
// The project's exception hierarchy. The library never aborts; apps catch lhmp::Error in main.

#include <stdexcept>
#include <string>

namespace lhmp {

/// Base of every error the library throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A value breaks a documented rule (bad argument, bad configuration value).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A file cannot be read or is malformed; the message names file, line and field.
class ParseError : public Error {
 public:
  using Error::Error;
};

/// A file cannot be opened or written.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace lhmp
