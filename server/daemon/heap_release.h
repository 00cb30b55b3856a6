// How the daemon hands freed heap back to the system (glibc's allocator; elsewhere a no-op).
//
// A preview, plot or table allocates and frees many blocks below the mmap threshold (main.cpp);
// glibc keeps those free pages in its arenas, pinned between long-lived blocks such as
// render-cache entries, so the retained memory grew with every render (under the 64-client mix
// of bench_service, RSS minus the render cache's bytes rose 148 -> 162 MiB from 1,000 to 6,000
// requests) until the daemon trimmed the heap after each one (malloc_trim; 139 -> 142 MiB). A trim after every render also cost the next one its
// buffers: their pages were given back and faulted in again (with the image of a 512² preview
// mapped and unmapped each time, some 2 ms of a 24 ms uncached preview). The render slots
// therefore trim only once the arenas hold at least kRetainedFreeHeap bytes of free blocks:
// one client's renders reuse the same free blocks, and the memory a mix of clients leaves
// behind is still bounded (bench_service's 64-client mix: 201 MiB after 6,000 requests, 202
// with a trim after every render).
#pragma once

#include <cstddef>

namespace brdfmap::service {

/// Free bytes the arenas may keep before a render slot's release trims them (16 MiB: a few
/// 512² previews' buffers).
constexpr std::size_t kRetainedFreeHeap = 16u << 20;

/// The bytes of free blocks the allocator's arenas hold (glibc mallinfo2's fordblks); 0 where
/// the allocator does not say.
std::size_t free_heap_bytes();

/// Returns the freed heap to the system now (malloc_trim): after a refused body, whose memory
/// must not stay resident.
void release_freed_heap();

/// Returns it only when the arenas hold at least `retained` bytes of free blocks; true when it
/// trimmed. What the render and send slots run after each release.
bool release_freed_heap_beyond(std::size_t retained);

}  // namespace brdfmap::service
