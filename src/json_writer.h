// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A streaming JSON writer for the reports: values are appended to a string as they come, with
// no document tree (building one allocated several nodes per point: 1.4 s for the 620-piece
// jigsaw's 34 MB report, against 0.13 s for its SVG of the same size). Private to src/.
//
// Output is compact (no spaces). Doubles are the shortest decimal that reads back as exactly
// the value (std::to_chars), with ".0" added to integral ones so that a reader keeps them
// floating point; -0 is written as 0.0 and a NaN or infinity as null (JSON has neither).
// Strings are escaped per RFC 8259; bytes that are not valid UTF-8 become U+FFFD.

#include "utf8.h"

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace kerf::detail {

class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(out) {}

  JsonWriter& begin_object() { return open('{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array() { return open('['); }
  JsonWriter& end_array() { return close(']'); }

  /// The next member's name (inside an object); its value follows.
  JsonWriter& key(std::string_view k) {
    separate();
    string_body(k);
    out_ += ':';
    after_key_ = true;
    return *this;
  }

  JsonWriter& null() {
    separate();
    out_ += "null";
    return *this;
  }
  JsonWriter& value(bool b) {
    separate();
    out_ += b ? "true" : "false";
    return *this;
  }
  JsonWriter& value(double v) {
    separate();
    if (!std::isfinite(v)) {
      out_ += "null";
      return *this;
    }
    if (v == 0) v = 0;  // -0
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    const std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
    out_ += s;
    if (s.find_first_of(".e") == std::string_view::npos) out_ += ".0";
    return *this;
  }
  template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  JsonWriter& value(I v) {
    separate();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_.append(buf, r.ptr);
    return *this;
  }
  JsonWriter& value(std::string_view s) {
    separate();
    string_body(s);
    return *this;
  }
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }

  /// key(k).value(v)
  template <class T>
  JsonWriter& field(std::string_view k, const T& v) {
    key(k);
    return value(v);
  }

  /// Every container opened has been closed.
  bool complete() const { return first_.empty() && !after_key_; }

 private:
  JsonWriter& open(char c) {
    separate();
    out_ += c;
    first_.push_back(true);
    return *this;
  }
  JsonWriter& close(char c) {
    assert(!first_.empty() && !after_key_);
    first_.pop_back();
    out_ += c;
    return *this;
  }
  // A comma before every value or key but the first in its container; none after a key.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out_ += ',';
    first_.back() = false;
  }

  void string_body(std::string_view s) {
    out_ += '"';
    append_utf8(out_, s, [](std::string& o, char ch) {
      static constexpr char hex[] = "0123456789abcdef";
      const auto c = static_cast<unsigned char>(ch);
      switch (c) {
        case '"': o += "\\\""; break;
        case '\\': o += "\\\\"; break;
        case '\n': o += "\\n"; break;
        case '\r': o += "\\r"; break;
        case '\t': o += "\\t"; break;
        case '\b': o += "\\b"; break;
        case '\f': o += "\\f"; break;
        default:
          if (c < 0x20) {
            o += "\\u00";
            o += hex[c >> 4];
            o += hex[c & 15];
          } else {
            o += ch;
          }
      }
    });
    out_ += '"';
  }

  std::string& out_;
  std::vector<bool> first_;  // per open container: nothing written in it yet
  bool after_key_ = false;
};

}  // namespace kerf::detail
