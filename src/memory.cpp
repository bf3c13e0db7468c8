// SPDX-License-Identifier: GPL-3.0-or-later
// kerf::ScratchMemory: the public switch of the block cache in large_alloc.h; and whether the
// kernel offers transparent huge pages, which large_alloc.h asks once.

#include <kerf/memory.h>

#include "large_alloc.h"

#include <fstream>
#include <string>

namespace kerf {

ScratchMemory::ScratchMemory() {
  if (detail::BlockCache* c = detail::BlockCache::get()) c->enter();
}

ScratchMemory::~ScratchMemory() {
  if (detail::BlockCache* c = detail::BlockCache::get()) c->leave();
}

std::size_t ScratchMemory::kept_bytes() {
  const detail::BlockCache* c = detail::BlockCache::get();
  return c ? c->kept() : 0;
}

namespace detail {

bool huge_pages_enabled() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(f, line);
  return line.find("[always]") != std::string::npos || line.find("[madvise]") != std::string::npos;
}

}  // namespace detail

}  // namespace kerf
