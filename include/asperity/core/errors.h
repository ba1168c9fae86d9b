#pragma once
/// \file errors.h
/// \brief The three exception types thrown by asperity (PMP's exceptions.h pattern).

#include <cstdio>
#include <stdexcept>
#include <string>

namespace asperity {

/// A violated precondition: empty mesh, non-finite coordinate, out-of-range index,
/// invalid option value. The message names the function and the offending field.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file that cannot be opened, read or written; the message names the path.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file whose content is malformed or truncated; the message names the path and,
/// for text formats, the line.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
/// A number as the messages print it (%g: "1e-300", "0.25", "nan", "inf").
inline std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
}  // namespace detail

}  // namespace asperity
