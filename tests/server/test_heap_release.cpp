// The daemon's heap release (server/daemon/heap_release.h): the render slots give freed heap
// back to the system only past a bound of free blocks, so that one client's renders reuse
// their buffers instead of faulting them in again, while what a mix leaves behind stays bounded.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include <unistd.h>

#include "daemon/heap_release.h"

using namespace brdfmap::service;

namespace {

/// This process's resident bytes (/proc/self/statm).
std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

/// 32 MiB of freed 64 KiB blocks (below glibc's mmap threshold, so in the arena), each kept
/// from the others and from the arena's top by its neighbour still in use (every other block
/// of one run; small pins could come from blocks freed elsewhere); `pins` holds those.
void leave_freed_blocks(std::vector<char*>& pins) {
  std::vector<char*> blocks;
  for (int k = 0; k < 1024; ++k) {
    char* block = static_cast<char*>(std::malloc(64 * 1024));
    REQUIRE(block);
    std::memset(block, k & 0xff, 64 * 1024);  // resident
    // Why: the compiler may drop an allocation whose contents are never read.
    asm volatile("" : : "r"(block) : "memory");
    (k % 2 == 0 ? blocks : pins).push_back(block);
  }
  for (char* block : blocks) std::free(block);
}

}  // namespace

TEST_CASE("the heap is trimmed only past the free bytes the slots may keep", "[service][memory]") {
#ifndef __GLIBC__
  SKIP("glibc's allocator only");
#endif
  std::vector<char*> pins;
  leave_freed_blocks(pins);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's allocator replaces glibc's: it reports no free arena bytes, and the slots
  // then never trim.
  CHECK_FALSE(release_freed_heap_beyond(kRetainedFreeHeap));
  for (char* pin : pins) std::free(pin);
  return;
#endif
  const std::size_t free_before = free_heap_bytes();
  INFO("free heap " << free_before << " bytes, resident " << resident_bytes());
  REQUIRE(free_before >= (24u << 20));
  // Below the bound: nothing is given back, the freed blocks stay resident for reuse.
  const std::size_t resident_before = resident_bytes();
  CHECK_FALSE(release_freed_heap_beyond(free_before + (64u << 20)));
  CHECK(resident_bytes() + (4u << 20) > resident_before);
  // Past it: trimmed, and most of the 32 MiB leaves the resident set.
  CHECK(release_freed_heap_beyond(kRetainedFreeHeap));
  const std::size_t resident_after = resident_bytes();
  INFO("resident after the trim " << resident_after);
  CHECK(resident_after + (16u << 20) < resident_before);
  for (char* pin : pins) std::free(pin);
}
