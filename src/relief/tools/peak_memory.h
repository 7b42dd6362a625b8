// The process's peak resident memory so far (getrusage RUSAGE_SELF ru_maxrss), for the render
// log's bytes per triangle and relief_bench --part scale.
#pragma once

#include <cstdint>

namespace relief {

uint64_t peak_rss_bytes();

}  // namespace relief
