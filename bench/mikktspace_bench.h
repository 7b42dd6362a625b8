// MikkTSpace throughput benchmark (see mikktspace_bench.cpp). Call from relief_bench's main().
#pragma once

// Options (argv, or environment variables; argv wins; unknown arguments are ignored so that it can share
// a command line with other benchmarks):
//   --mikk-size N     grid size in quads per side (default 708: 2*708*708 = 1.0M triangles), RELIEF_MIKK_SIZE
//   --mikk-reps N     timed repetitions per case (default 3), RELIEF_MIKK_REPS
//   --mikk-threads N  largest thread count to time (default 2; cases run with 1 and N), RELIEF_MIKK_THREADS
// RELIEF_MIKK_PHASES=1 prints the per-phase split of the best repetition.
void run_mikktspace_bench(int argc, char** argv);
