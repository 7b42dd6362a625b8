// Mip chains (texture_mips.cpp): box-filtered levels down to 1x1, each from the one before (in
// float, so quantisation does not accumulate), stored in the base level's kind of format.
//
// Colour and data textures average the decoded linear values (sRGB textures are re-encoded to
// sRGB for storage). Normal maps average the decoded unit vectors of level 0 *without*
// renormalising (Toksvig 2005, "Mipmapping Normal Maps", J. Graphics Tools 10(3)): the shortening
// of the average measures how much the normals under the footprint spread, which the renderer
// turns into extra GGX roughness (shading_point.cpp). Normal-map levels >= 1 are stored with three
// channels (X, Y, Z of the short vector; a two-channel or BC5 base cannot carry the length).
#pragma once

#include "relief/texture/texture.h"

namespace relief {

// Appends the mip levels of levels[0] to the texture (replacing any others).
void build_mip_chain(Texture& t);

// Size of level `level` of a w x h image: each side halves (rounding down), at least 1.
inline int mip_size(int size, int level) { return std::max(1, size >> level); }

}  // namespace relief
