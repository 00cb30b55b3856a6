#include "daemon/heap_release.h"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace brdfmap::service {

std::size_t free_heap_bytes() {
#ifdef __GLIBC__
  return mallinfo2().fordblks;
#else
  return 0;
#endif
}

void release_freed_heap() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

bool release_freed_heap_beyond(std::size_t retained) {
  if (free_heap_bytes() < retained) return false;
  release_freed_heap();
  return true;
}

}  // namespace brdfmap::service
