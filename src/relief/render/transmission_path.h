// Paths that cross surfaces (KHR_materials_transmission, _diffuse_transmission, _volume): the
// crossing rule, and Beer–Lambert absorption inside closed transmissive meshes. The path tracer
// calls these only where a material transmits (shading/dielectric_btdf.h, bsdf_transmits) or a
// path is inside a volume; every other path takes exactly the branches it took before.
//
// The crossing rule is the refraction counterpart of the valid-reflection rule: a sampled direction
// must lie on the side of the GEOMETRIC surface its lobe says: above it for a reflection, below it
// for a transmission (BsdfSample::transmitted). A refracted direction that a normal map bends back
// to the viewer's side, or a reflection below the surface, carries nothing (no leaks). Total
// internal reflection is a reflection (dielectric_btdf.h handles it in the BTDF), not a loss.
//
// Inside or outside: kept simple. A path is inside a volume after a transmission through a FRONT
// face of a material with a volume (thickness > 0), and outside again after a transmission through
// a BACK face; thin-walled materials never change it. One level only (no nested media: glass in
// water takes the inner one's absorption and forgets the outer's); meshes must be closed and
// consistently oriented, as KHR_materials_volume requires ("the volume ... bounded by the mesh").
#pragma once

#include <cmath>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief {

struct PathMedium {
  bool inside = false;  // the path is inside a volume
  Vec3f sigma{0.f};     // its absorption coefficient σ_a per world unit (0: clear)
};

// KHR_materials_volume: "attenuationColor is the color that white light turns into due to
// absorption when reaching the attenuation distance", so exp(-σ d) = c at d = attenuationDistance:
// σ = -ln(c) / d per channel; distance 0 (the loader's "infinite") or c = 1: no absorption; c = 0:
// the channel is fully absorbed (σ = ∞).
Vec3f volume_absorption(const VolumeMaterial& v);

// Beer–Lambert: exp(-σ t) per channel, for a segment of length t (∞ for a ray that left an open
// mesh: 0 where σ > 0, 1 where σ = 0).
Vec3f medium_transmittance(const PathMedium& m, float t);

// The medium after a transmitted sample at a hit on `mat`, seen from the front face or not.
PathMedium medium_after_crossing(const PathMedium& m, const Material& mat, bool front_face);

// The crossing rule above: wi_dot_ng = dot(wi, ng) with ng on the viewer's side.
inline bool sample_on_lobe_side(bool transmitted, float wi_dot_ng) { return transmitted ? wi_dot_ng < 0 : wi_dot_ng > 0; }

}  // namespace relief
