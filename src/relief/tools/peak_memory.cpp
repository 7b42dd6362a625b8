#include "relief/tools/peak_memory.h"

#include <sys/resource.h>

namespace relief {

uint64_t peak_rss_bytes() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return uint64_t(u.ru_maxrss) * 1024;  // Linux reports KiB
}

}  // namespace relief
