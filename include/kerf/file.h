// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file file.h
/// Writing output files safely: atomically (a reader sees the old file or the whole new one,
/// never a partial one) and never over an input.

#include <kerf/error.h>

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace kerf {

/// Where a writer sends text as it makes it, a piece at a time (report.h, preview.h).
using TextSink = std::function<void(std::string_view)>;

/// Writes `content` to `path` atomically: it is written to a temporary file in the same
/// directory, flushed to disk and renamed over `path`. Io error, with `path` left untouched,
/// when any step fails or when `path` names the same file as one of `inputs` (compared by
/// device and inode, so links and relative spellings are caught).
Status write_file_atomic(const std::string& path, std::string_view content,
                         const std::vector<std::string>& inputs = {});

/// Several output files replaced together, each written as soon as it is added, so that a caller
/// can render one, add it and free it before rendering the next (peak memory: the largest output,
/// not their sum). `add` writes the content to a temporary file beside its path and flushes it;
/// `commit` renames every temporary over its path, in the order added. Until `commit`, no output
/// file is touched: after a failed `add`, or when the object is destroyed uncommitted, the
/// temporaries are removed and the old files stay as they were. (The renames themselves are one
/// after another: if one fails, those before it have already been replaced.) The same checks as
/// write_file_atomic: never over one of `inputs`.
class OutputFiles {
 public:
  explicit OutputFiles(std::vector<std::string> inputs = {});
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  /// Writes `content` for `path` to a temporary file. After an error every later call fails.
  Status add(const std::string& path, std::string_view content);
  /// The same, with the content made by `render` and written as it goes (a writer given the sink
  /// sends its text a piece at a time: the whole output is never in memory). If `render` throws,
  /// the set fails and the exception propagates.
  Status add(const std::string& path, const std::function<void(const TextSink&)>& render);
  /// Renames every temporary into place; the first failure is returned (the temporaries not yet
  /// renamed are removed).
  Status commit();

 private:
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, std::string>> staged_;  // (temporary, path)
  bool failed_ = false;
  void discard() noexcept;
};

}  // namespace kerf
