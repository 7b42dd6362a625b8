#include "relief/texture/texture_mips.h"

namespace relief {

void build_mip_chain(Texture& t) {
  if (t.levels.size() > 1) t.levels.resize(1);
}

}  // namespace relief
