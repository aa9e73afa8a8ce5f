#include "core/process_heap.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <limits>

namespace medmesh {

namespace {

// The reservation: freed at once but kept (the trim threshold is at its maximum), so malloc
// carves later blocks out of it.
void heap_in_huge_pages() {
#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(M_TOP_PAD)
  // Opt-in: measured on this project's 2-core VMs on 2026-12-24, the first touch of each 2 MB page
  // cost more than the faults it saved (100k-segment medial axis 1.55x-1.63x the raw Voronoi time
  // with them, 1.37x-1.48x without; a cold 3D medial surface 10-25% slower).
  const char* on = std::getenv("MEDMESH_HUGE_PAGES");
  if (!on || !*on || *on == '0') return;
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  constexpr int kReserve = 1 << 30;
  const auto before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  mallopt(M_TOP_PAD, kReserve);
  // A block beyond the current top: the heap grows by it and the reserve. Volatile, or the
  // compiler drops the pair.
  void* volatile p = std::malloc(kHuge);
  std::free(p);
  mallopt(M_TOP_PAD, 128 * 1024);  // glibc's default again for any later growth
  const auto after = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t lo = (before + kHuge - 1) & ~(kHuge - 1), hi = after & ~(kHuge - 1);
  if (before != static_cast<std::uintptr_t>(-1) && hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

}  // namespace

void configure_process_heap() {
#if defined(__linux__) && defined(M_MMAP_MAX)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  heap_in_huge_pages();
#endif
}

}  // namespace medmesh
