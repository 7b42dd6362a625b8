// Displacement benchmark (see displacement_bench.cpp). Call from relief_bench's main() for
// --part displacement.
#pragma once

// Options (argv, or environment variables; argv wins; unknown arguments are ignored so that it can
// share a command line with the other parts):
//   --disp-size N     image side in pixels the tessellation is made for and rendered at (default 512), RELIEF_DISP_SIZE
//   --disp-spp N      samples per pixel of the timed renders (default 16), RELIEF_DISP_SPP
//   --disp-threads N  worker threads (default 0 = all cores), RELIEF_DISP_THREADS
int run_displacement_bench(int argc, char** argv);
