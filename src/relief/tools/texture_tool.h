// `relief texture IN [-o OUT]`: normal-map utilities.
//   --from-height     IN is a height map (channel 0, white = high): write its normal map, slopes
//                     from central differences in texels times --strength, in --convention
//   --flip-green      G = 1 - G (OpenGL <-> DirectX)
//   -o OUT.png|.dds   8-bit RGB PNG, or BC5 DDS (X, Y; stb_dxt's encoder, relief's DDS header)
//   --stats           mean length of the decoded normals, fraction of texels with blue <= 0.5,
//                     whether relief stores it as two channels, likely convention
//   --guess-convention  the likely convention and how sure (see guess_normal_map_convention)
#pragma once

#include <ostream>
#include <string>

#include "relief/image/image.h"
#include "relief/texture/texture.h"

namespace relief {

struct TextureToolOptions {
  std::string input;
  std::string output;
  bool from_height = false;
  float strength = 1;
  std::string convention = "opengl";  // of the written normal map (--from-height) 
  bool flip_green = false;
  bool stats = false;
  bool guess_convention = false;
  ImageLimits limits;
};

void run_texture_tool(const TextureToolOptions& options, std::ostream& out);

// A normal map (RGB or RG in [0,1]) from a height map: n = normalize(-s·∂h/∂x, s·∂h/∂Y, 1) with Y
// up the image (OpenGL), green negated for DirectX; central differences, wrapping at the edges.
Image normal_map_from_height_image(const Image& height, float strength, bool directx);

// Which convention a tangent-space normal map was most likely made in. A map baked from a surface
// is the gradient of a height field: with the right reading of green, the slopes
// (p, q) = (-x/z, ±y/z) are a gradient, so their discrete curl ∂q/∂x - ∂p/∂y vanishes; with the
// wrong sign, the curl is -2·∂²h/∂x∂y. Compares the curl energy of both readings.
struct ConventionGuess {
  bool directx = false;
  double confidence = 0;            // 1 - (smaller curl energy / larger); 0 = cannot tell
  double curl_opengl = 0, curl_directx = 0;  // mean squared curl of each reading
  bool decided() const { return confidence >= 0.3; }
};
ConventionGuess guess_normal_map_convention(const Image& map);

struct NormalMapStats {
  double mean_length = 0;       // of 2·texel - 1 (Z reconstructed for two-channel maps)
  double blue_at_most_half = 0; // fraction of texels with blue <= 0.5 (0 without a blue channel)
  bool two_channel = false;     // relief stores it as X, Y (no blue, or a redundant one)
  ConventionGuess convention;
};
NormalMapStats normal_map_stats(const RawImage& raw);
// The same of a normal map as a scene holds it (level 0, decoded as lookups decode it: a two-channel
// map with its Z rebuilt), for `relief view`'s per-map report: the figures of `relief texture
// --stats` on the map's file, up to the rounding of a dropped blue channel.
NormalMapStats normal_map_stats(const Texture& texture);

}  // namespace relief
