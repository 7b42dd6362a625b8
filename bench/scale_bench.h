// Scale benchmark (scale_bench.cpp), relief_bench --part scale: load seconds, BVH build seconds,
// peak RSS, bytes per triangle and the render seconds of a fixed small frame, for 1 M, 4 M and
// 16 M unique triangles and for 1 billion instanced triangles (10,000 EXT_mesh_gpu_instancing
// instances of a 100 k-triangle mesh), each case in a fresh process (fork), with Blender 3.4
// Cycles' peak memory on the unique-triangle files beside them. Call from relief_bench's main()
// before anything starts TBB threads.
#pragma once

// Options (argv; unknown arguments are ignored so that it can share a command line):
//   --scale-cache DIR      where the generated .gltf/.bin files are kept (default scale_cache)
//   --scale-sizes LIST     unique-triangle cases in millions (default 1,4,16)
//   --scale-instances N    instances of the 100 k mesh (default 10000)
//   --scale-blender MAXM   run Blender on the unique cases up to MAXM million triangles (default
//                          16; 0 = no Blender)
//   --scale-bvh Q          auto|low|medium|high (default auto)
int run_scale_bench(int argc, char** argv);
