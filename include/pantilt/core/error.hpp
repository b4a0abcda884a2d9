/// @file error.hpp
/// The exceptions pantilt throws. The library never prints or exits; it throws one of these
/// (or returns a status where failure is a normal outcome, as for an unreachable aim target).
#pragma once

#include <stdexcept>
#include <string>

namespace pantilt {

/// Base of every exception pantilt throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input that cannot be used: a malformed file, an out-of-range value, a degenerate model.
/// The message names where (file:line, key, frame) and what was wrong.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A file could not be read or written (missing, unreadable, disk full).
class FileError : public Error {
 public:
  using Error::Error;
};

/// The work was stopped from outside before it ended (a caller's cancel check said so, as
/// Python's Ctrl-C does): nothing was computed to use.
class Cancelled : public Error {
 public:
  using Error::Error;
};

}  // namespace pantilt
