// The built-in "surfaces" demo (`relief render --demo surfaces`): one height map (a grid of domes)
// on three spheres, as a normal map baked from it (left), as a bump (middle) and as displacement
// (right, mode Both), on a floor under a low sun, so that silhouettes and shadows tell them apart.
#pragma once

#include "relief/scene/scene.h"

namespace relief {

Scene make_surfaces_demo_scene();

// The demo's height field on [0,1)², periodic: `cells`×`cells` domes of height 1 on a 0 background.
float height_domes(float x, float y, int cells);

}  // namespace relief
