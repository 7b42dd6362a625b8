// Padding of baked maps: the islands' values spread into the empty texels around them, one ring of
// texels per step, so that bilinear lookups and mip levels near a UV seam average island texels
// with copies of their neighbours instead of with the background (which would draw dark or flat
// lines along every seam).
#pragma once

#include <cstdint>
#include <vector>

#include "relief/math/vec.h"

namespace relief::bake {

// `steps` times: every texel not yet filled with at least one filled 8-neighbour takes the mean of
// those neighbours (unit vectors renormalised) and becomes filled. Each step reads the previous
// step's maps only, so the result does not depend on the order of the texels or on threads.
// object_normal may be null.
void dilate_texels(int size, int steps, std::vector<uint8_t>* filled, std::vector<Vec3f>* tangent_normal,
                   std::vector<Vec3f>* object_normal, std::vector<float>* height);

}  // namespace relief::bake
