// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file error.h
/// kerf's one error model: functions that can fail on bad input return `Expected<T>`, holding
/// either a value or an `Error` with a kind, a message and, for parse errors, where it happened.
/// Non-fatal findings are `Warning`s carried in the result value itself.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace kerf {

/// What went wrong, coarsely; the message says the rest.
enum class ErrorKind {
  Io,               ///< a file could not be read or written
  Parse,            ///< the input is not well-formed (XML syntax, path grammar)
  InvalidInput,     ///< well-formed but unusable: NaN/inf, out-of-range coordinates, no <svg> root
  LimitExceeded,    ///< larger than a declared limit (bytes, elements, segments, nesting)
  InvalidArgument,  ///< a caller-supplied option is out of range (e.g. tolerance <= 0)
};

/// Stable lower-case name of an error kind, as written in reports ("parse", "limit-exceeded", ...).
const char* to_string(ErrorKind kind);

/// Where in the input something happened. Lines and columns are 1-based; 0 means unknown.
struct Location {
  int line = 0;
  int column = 0;
  std::string element;  ///< element id or document path, when known
  friend bool operator==(const Location&, const Location&) = default;
};

/// A failure: the operation produced no result.
struct Error {
  ErrorKind kind = ErrorKind::InvalidInput;
  std::string message;
  Location where;

  /// One line: "kind: message (line L, column C, element E)".
  std::string describe() const;
};

/// A non-fatal finding: the operation produced a result but the user should know this.
struct Warning {
  std::string code;  ///< stable kebab-case tag, e.g. "skipped-element", "no-physical-size"
  std::string message;
  Location where;
  friend bool operator==(const Warning&, const Warning&) = default;
};

/// A value or an Error (std::expected is C++23; this is the subset kerf needs).
template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Expected(Error error) : v_(std::move(error)) {}      // NOLINT(google-explicit-constructor)

  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    assert(has_value());
    return std::get<0>(v_);
  }
  const T& value() const& {
    assert(has_value());
    return std::get<0>(v_);
  }
  T&& value() && {
    assert(has_value());
    return std::get<0>(std::move(v_));
  }
  const Error& error() const {
    assert(!has_value());
    return std::get<1>(v_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> v_;
};

/// The value of an operation that succeeds with nothing to return.
struct Done {};
/// Success or an Error.
using Status = Expected<Done>;

}  // namespace kerf
