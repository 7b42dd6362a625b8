// Shadowing terms that darken a BSDF lit from directions that the shading normal favours but the
// geometric surface does not: the "bump terminator" fixes of other renderers, for `--shading-normals
// chiang|estevez` (their looks, when a user needs to match Cycles or Mitsuba 3). Both work in the
// local shading frame (z = the shading normal ns); `ng` is the unit geometric normal on the side
// being shaded, in that frame; `wi` the unit light direction. Both are in [0, 1], 1 when ns == ng.
#pragma once

#include "relief/math/vec.h"

namespace relief {

// Chiang, Li, Burley 2019, "Taming the Shadow Terminator" (SIGGRAPH Talks), §2: the fraction of a
// bumped surface's projected area that the light sees, G = min(1, <ng,wi> / (<ns,wi> <ns,ng>)),
// made smooth at G = 1 with the cubic  -G³ + G² + G  (value and first derivative 1 at G = 1).
// 0 when wi is below either surface. Meant for the diffuse lobe.
float chiang_shadowing(Vec3f ng, Vec3f wi);

// Conty Estevez, Lecocq, Stein 2019, Ray Tracing Gems ch. 12: the angle between ns and ng is read
// as the roughness of a GGX microsurface, α² = clamp(tan²θd / 8, 0, 1), and the light is shadowed
// by that surface's Smith G1 along wi measured from ns, G1 = 2 / (1 + sqrt(1 + α² tan²θi)).
float estevez_shadowing(Vec3f ng, Vec3f wi);

}  // namespace relief
