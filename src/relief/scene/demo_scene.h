// The built-in demo scene: a sphere, a torus and a tiled floor with procedural normal maps
// (waves, rivets, bricks) made in memory, one area light and the default sky. No files needed.
#pragma once

#include <functional>

#include "relief/scene/scene.h"

namespace relief {

Scene make_demo_scene();

// A tangent-space normal map (RGB in [0,1], OpenGL convention: green = +V up the image) from a
// periodic height field h(x, y) on [0,1)² (y down the image), by central differences.
// `strength` scales the slopes.
Image normal_map_from_height(int size, const std::function<float(float, float)>& height, float strength);

// The demo's height fields, periodic on [0,1)².
float height_bricks(float x, float y);
float height_rivets(float x, float y);
float height_waves(float x, float y);

}  // namespace relief
