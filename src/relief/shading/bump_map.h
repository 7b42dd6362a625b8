// Bump mapping: the shading normal of a surface moved along its normal by a height texture,
// without moving the geometry (Blinn, "Simulation of Wrinkled Surfaces", SIGGRAPH 1978).
//
// Derivation and sign convention. Let p(u, v) be the surface, N its unit normal and the perturbed
// surface p' = p + s·h(u, v)·N (s = the material's scale in world units per unit of height). With
// v_up = 1 - v (up the image, as glTF normal maps and relief's bitangent B point) and the tangent
// frame T = ∂p/∂u / Lu, B = ∂p/∂v_up / Lv, Lu = |∂p/∂u|, Lv = |∂p/∂v_up| (T ⊥ B assumed, which
// holds for unskewed UVs; B = sign·N×T), and neglecting the term s·h·∂N/∂u (the surface's own
// curvature times a small height, Blinn's approximation):
//   ∂p'/∂u    ≈ Lu·T + s·hu·N,     ∂p'/∂v_up ≈ Lv·B + s·hv·N     (hu = ∂h/∂u, hv = ∂h/∂v_up)
//   ∂p'/∂u × ∂p'/∂v_up = Lu·Lv·(T×B) + Lu·s·hv·(T×N) + s·hu·Lv·(N×B)
// With T×B = σN, T×N = -σB, N×B = -σT (σ = the bitangent sign) this is
//   σ·Lu·Lv·( N - (s·hu/Lu)·T - (s·hv/Lv)·B ),
// and oriented like N (multiplied by σ) the bumped normal is
//   N' = normalize( N - (s·hu/Lu)·T - (s·hv/Lv)·B ),
// i.e. the tangent-space normal (-s·hu/Lu, -s·hv/Lv, 1). Convention: where the height rises along +u
// the normal tilts toward -T (it faces away from the slope's uphill direction, as the real surface
// p' does), and likewise toward -B where it rises up the image. This is the same tangent-space
// normal that normal_map_from_height (scene/demo_scene.h) bakes, with strength s/L for Lu = Lv = L.
//
// Differences: the height gradient is a central difference over one texel of the height texture
// (bilinear lookups at ±1 texel), so it is the gradient of the texture's own bilinear surface at
// its resolution, independent of the distance to the camera (relief traces no ray differentials).
#pragma once

#include "relief/math/vec.h"
#include "relief/shading/shading_frame.h"
#include "relief/texture/texture.h"

namespace relief {

// The height (channel 0) of a height texture at mesh UV `uv` (the reference's transform applied).
float sample_height(const Texture& tex, const TextureRef& ref, Vec2f uv);

// (∂h/∂u, ∂h/∂v_up) with respect to the MESH's UVs: a central difference over one texel in the
// texture's (transformed) coordinates, taken back to mesh UVs by the chain rule through the linear
// part of KHR_texture_transform. v_up = 1 - v, so the second component is -∂h/∂v.
Vec2f height_gradient(const Texture& tex, const TextureRef& ref, Vec2f uv);

// (Lu, Lv) = (|∂p/∂u|, |∂p/∂v|) of a triangle with positions p[3] and UVs uv[3], measured in the
// tangent plane of the unit normal n (so that a displaced micro-triangle reports the lengths of the
// undisplaced surface under it). (0, 0) when the triangle has no UV area.
Vec2f uv_lengths(const Vec3f p[3], const Vec2f uv[3], Vec3f n);

// The tangent-space bumped normal normalize(-s·g.x/L.x, -s·g.y/L.y, 1) (see the derivation above);
// (0, 0, 1) when a length is zero.
Vec3f bump_tangent_space_normal(Vec2f gradient, Vec2f lengths, float scale);

// Bump on top of a shading normal ns (normal map first, then bump): the tangent frame is re-built
// around ns (T Gram-Schmidt'ed against it, same sign) and the bumped tangent-space normal applied
// in it. With ns = f.n this is exactly N' above.
Vec3f apply_bump(const TangentFrame& f, Vec3f ns, Vec3f n_ts, float sign);

}  // namespace relief
