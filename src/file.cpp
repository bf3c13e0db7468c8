// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace kerf {

namespace {

// Writes `content` to a fresh temporary file beside `path` (after checking that `path` is not one
// of `inputs`), flushed to disk; its name, or an Io error with nothing left behind.
Expected<std::string> write_temporary(const std::string& path, const std::function<void(const TextSink&)>& render,
                                      const std::vector<std::string>& inputs) {
  struct stat out_st {};
  if (::stat(path.c_str(), &out_st) == 0) {
    for (const auto& in : inputs) {
      struct stat in_st {};
      if (::stat(in.c_str(), &in_st) == 0 && in_st.st_dev == out_st.st_dev && in_st.st_ino == out_st.st_ino)
        return Error{ErrorKind::Io, "refusing to overwrite the input file " + in + " with output " + path, {}};
    }
  }
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  std::string tmpl = dir + "/." + path.substr(slash == std::string::npos ? 0 : slash + 1) + ".XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) return Error{ErrorKind::Io, "cannot create a temporary file in " + dir + ": " + std::strerror(errno), {}};
  auto fail = [&](const std::string& what) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmpl.c_str());
    return Error{ErrorKind::Io, what + " " + path + ": " + std::strerror(e), {}};
  };
  int write_error = 0;  // the first write's errno; later pieces are dropped
  const TextSink sink = [&](std::string_view text) {
    for (std::size_t off = 0; write_error == 0 && off < text.size();) {
      const ssize_t w = ::write(fd, text.data() + off, text.size() - off);
      if (w < 0) {
        if (errno != EINTR) write_error = errno;
        continue;
      }
      off += static_cast<std::size_t>(w);
    }
  };
  try {
    render(sink);
  } catch (...) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw;
  }
  if (write_error != 0) {
    errno = write_error;
    return fail("cannot write");
  }
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) return fail("cannot flush");
  if (::close(fd) != 0) {
    ::unlink(tmpl.c_str());
    return Error{ErrorKind::Io, "cannot close " + path, {}};
  }
  return tmpl;
}

}  // namespace

Status write_file_atomic(const std::string& path, std::string_view content,
                         const std::vector<std::string>& inputs) {
  OutputFiles out(inputs);
  if (auto s = out.add(path, content); !s) return s;
  return out.commit();
}

OutputFiles::OutputFiles(std::vector<std::string> inputs) : inputs_(std::move(inputs)) {}

OutputFiles::~OutputFiles() { discard(); }

void OutputFiles::discard() noexcept {
  for (const auto& [tmp, path] : staged_) ::unlink(tmp.c_str());
  staged_.clear();
}

Status OutputFiles::add(const std::string& path, std::string_view content) {
  return add(path, [content](const TextSink& sink) { sink(content); });
}

Status OutputFiles::add(const std::string& path, const std::function<void(const TextSink&)>& render) {
  if (failed_) return Error{ErrorKind::Io, "not writing " + path + ": an earlier output of the same set failed", {}};
  failed_ = true;  // until the output is staged: an error or a throw below fails the set
  try {
    staged_.reserve(staged_.size() + 1);  // so that staging it cannot throw once it is written
    std::pair<std::string, std::string> entry{std::string(), path};
    auto tmp = write_temporary(path, render, inputs_);
    if (!tmp) {
      discard();
      return tmp.error();
    }
    entry.first = std::move(*tmp);
    staged_.push_back(std::move(entry));
  } catch (...) {  // out of memory, or thrown by render (write_temporary removed its temporary)
    discard();
    throw;
  }
  failed_ = false;
  return Done{};
}

Status OutputFiles::commit() {
  if (failed_) return Error{ErrorKind::Io, "not committing a set of outputs of which one failed", {}};
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    const auto& [tmp, path] = staged_[i];
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      const int e = errno;
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i));  // renamed already
      failed_ = true;
      discard();
      return Error{ErrorKind::Io, "cannot rename into " + path + ": " + std::strerror(e), {}};
    }
  }
  staged_.clear();
  return Done{};
}

}  // namespace kerf
