// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Text made a piece at a time: writers append to buf() and call boundary() between items (a
// piece's path, a report's piece object); with a sink the buffer goes to it whenever it has
// passed kFlushBytes there, so a large output is never whole in memory; without one the text is
// kept and returned whole by finish(). Private to src/.

#include <kerf/file.h>

#include <cstddef>
#include <string>

namespace kerf::detail {

class TextOut {
 public:
  static constexpr std::size_t kFlushBytes = std::size_t{1} << 20;
  explicit TextOut(const TextSink* sink) : sink_(sink) {
    if (sink_) buf_.reserve(kFlushBytes + kFlushBytes / 4);
  }
  std::string& buf() { return buf_; }
  /// Reserve for the whole text when it is kept (the sink's buffer stays about kFlushBytes).
  void reserve_whole(std::size_t n) {
    if (!sink_) buf_.reserve(n);
  }
  void boundary() {
    if (sink_ && buf_.size() >= kFlushBytes) flush();
  }
  /// The whole text without a sink; with one, the rest goes to it and the result is empty.
  std::string finish() {
    if (!sink_) return std::move(buf_);
    flush();
    return {};
  }

 private:
  void flush() {
    (*sink_)(buf_);
    buf_.clear();
  }
  const TextSink* sink_;
  std::string buf_;
};

}  // namespace kerf::detail
