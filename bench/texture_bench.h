// Texture benchmark (texture_bench.cpp), relief_bench --part texture. Call from relief_bench's main().
#pragma once

#include "relief/scene/scene.h"

// Options (argv; unknown arguments are ignored so that it can share a command line):
//   --tex-size N      side of the textures (default 2048)
//   --tex-lookups N   lookups per timed case (default 4000000)
//   --tex-reps N      repetitions per case, best reported (default 3)
//   --tex-scene-spp N samples per pixel of the scene renders (default 4; 256x256, depth 3)
//   --tex-write-gltf DIR  only write a DamagedHelmet-like asset to DIR (h.gltf: a 65k-triangle
//                     sphere, five 2048² PNG textures: base colour, metallic-roughness, normal,
//                     emissive, occlusion) for measuring `relief render` itself
void run_texture_bench(int argc, char** argv);

// The scene of the bench's textured renders: a normal-mapped sphere with five size² textures and a
// metal torus with a second normal map, under a constant sky of 0.8 (the caller may change it).
relief::Scene make_texture_bench_scene(int size);
