// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/memory.h>

#include "large_alloc.h"

namespace kerf {

std::size_t cached_memory_bytes() {
#ifdef KERF_LARGE_PAGES
  return detail::LargeBlockCache::instance().cached_bytes();
#else
  return 0;
#endif
}

void release_cached_memory() {
#ifdef KERF_LARGE_PAGES
  detail::LargeBlockCache::instance().release();
#endif
}

}  // namespace kerf
