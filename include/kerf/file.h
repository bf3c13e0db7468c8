// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file file.h
/// Writing output files safely: atomically (a reader sees the old file or the whole new one,
/// never a partial one) and never over an input.

#include <kerf/error.h>

#include <string>
#include <string_view>
#include <vector>

namespace kerf {

/// Writes `content` to `path` atomically: it is written to a temporary file in the same
/// directory, flushed to disk and renamed over `path`. Io error, with `path` left untouched,
/// when any step fails or when `path` names the same file as one of `inputs` (compared by
/// device and inode, so links and relative spellings are caught).
Status write_file_atomic(const std::string& path, std::string_view content,
                         const std::vector<std::string>& inputs = {});

}  // namespace kerf
