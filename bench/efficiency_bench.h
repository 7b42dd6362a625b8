// relief_bench --part efficiency: RMSE against a cached high-spp reference versus time, per sampler.
#pragma once

namespace relief_bench {

int run_efficiency_bench(int argc, char** argv);

}  // namespace relief_bench
