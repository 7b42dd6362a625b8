// Mip chains (texture_mips.cpp).
#pragma once

#include "relief/texture/texture.h"

namespace relief {

// Appends the mip levels of levels[0] to the texture (replacing any others).
void build_mip_chain(Texture& t);

}  // namespace relief
