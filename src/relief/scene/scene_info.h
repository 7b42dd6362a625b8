// describe_scene: the human-readable summary `relief info` prints.
#pragma once

#include <string>

#include "relief/scene/scene.h"

namespace relief {

std::string describe_scene(const Scene& scene);

}  // namespace relief
