// Image: plain float pixel storage, and the readers/writers relief uses (stb, OpenEXR).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "relief/math/vec.h"

namespace relief {

// Row-major, top row first (as PNG/EXR store them), `channels` floats per pixel.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  int source_bits = 8;  // bits per channel in the file it came from (8, 16, 32 for float formats)
  std::vector<float> pixels;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.f) {}
  bool empty() const { return width == 0 || height == 0; }
  float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
  // Channels 0..2 as a colour; grey images repeat channel 0; missing channels read 0.
  Vec3f rgb(int x, int y) const;
};

// Largest image dimension accepted on input (checked before any pixel allocation).
constexpr int kMaxImageDimension = 32768;

// Caps on decoded images, checked against the file header (stb_image's info, EXR dataWindow)
// before any pixel is allocated.
struct ImageLimits {
  int max_dimension = kMaxImageDimension;     // per side
  uint64_t max_pixels = uint64_t(1) << 28;    // width * height
  uint64_t max_file_bytes = uint64_t(1) << 31;  // read_image: larger files are refused unread
};

// How a decoded file's texels are stored before they become floats (or stay compact in a Texture).
enum class PixelFormat : uint8_t {
  U8,   // 8-bit unsigned per channel (value / 255)
  U16,  // 16-bit unsigned per channel, native byte order (value / 65535)
  F32,  // 32-bit float per channel
  BC4,  // 4x4 blocks of 8 bytes, one channel (DXGI BC4_UNORM)
  BC5,  // 4x4 blocks of 16 bytes, two channels (DXGI BC5_UNORM: a BC4 block for red, one for green)
};
// Bytes of a width x height image with `channels` channels in `format` (blocks round up to 4x4).
size_t pixel_bytes(PixelFormat format, int width, int height, int channels);

// A decoded image as the file stored it: 8-bit stays 8-bit, 16-bit 16-bit, float float, BC blocks
// BC blocks. Row-major, top row first (block rows for BC formats).
struct RawImage {
  int width = 0;
  int height = 0;
  int channels = 0;
  PixelFormat format = PixelFormat::U8;
  int source_bits = 8;  // 8, 16 or 32 (float); 8 for BC formats
  std::vector<uint8_t> data;  // pixel_bytes(format, width, height, channels) bytes
};

// Refuses (relief::Error "NAME: problem") a size outside the limits or without pixels.
void check_image_dimensions(int64_t width, int64_t height, const std::string& name, const ImageLimits& limits);

// Decodes PNG/JPEG/HDR/TGA/BMP (stb_image), EXR (OpenEXR, float channels at full precision), DDS
// (BC5/BC4, relief's own reader) or WebP (libwebp, image/webp_decode.h) from a file or memory. The
// float forms map 8/16-bit values to [0,1] exactly as stored (no colour conversion: callers decide
// sRGB vs linear) and decode BC blocks. Throws relief::Error "NAME: problem" on failure (also for
// images over `limits`, checked before any pixel is allocated); `name` is used only for messages.
Image read_image(const std::string& path, const ImageLimits& limits = {});
Image decode_image(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits = {});
RawImage read_image_raw(const std::string& path, const ImageLimits& limits = {});
RawImage decode_image_raw(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits = {});
// The float form of a raw image (BC blocks decoded).
Image to_float_image(const RawImage& raw);

// sRGB transfer function (IEC 61966-2-1).
float srgb_to_linear(float v);
float linear_to_srgb(float v);

// Writes an 8-bit PNG with `channels` 1..4, values already in display space [0,1]. Throws on failure.
void write_png(const std::string& path, const Image& image);
// The PNG file write_png writes, as bytes in memory.
std::vector<unsigned char> encode_png(const Image& image);
// A PNG of the same 8-bit codes encoded for speed (libpng, zlib level 1, the Sub filter on every
// row): about twice the bytes of write_png's file, in a small fraction of the time (stb's encoder
// tries five filters per row and deflates at level 8: 0.8 s for a 640x480 frame). For the frames
// `relief view` streams; decoded, the pixels are write_png's.
std::vector<unsigned char> encode_png_fast(const Image& image);
// The same at 16 bits per channel (libpng; stb_image_write has no 16-bit PNG), values in [0,1]
// rounded to 65535 steps: for data maps (baked normals and heights) that 8 bits would band.
void write_png16(const std::string& path, const Image& image);

// A named float layer of an EXR file: `image.channels` of 1 (name), 2 (name.U, name.V), 3 (name.R,
// name.G, name.B) or 4 (+A). The first layer may have an empty name: plain R, G, B, A.
struct ExrLayer {
  std::string name;
  const Image* image = nullptr;
};
// `samples_per_pixel` (if non-zero) is stored as the header attribute "relief:spp"; `attributes`
// are stored as further string attributes (name, value).
void write_exr(const std::string& path, const std::vector<ExrLayer>& layers, uint64_t samples_per_pixel = 0,
               const std::vector<std::pair<std::string, std::string>>& attributes = {});

// Every channel of a (single-part, scanline or tiled) EXR as 32-bit floats, by channel name, and its
// string attributes: for files relief wrote itself with extra layers and metadata (render parts).
struct ExrChannels {
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> channels;  // width * height floats each, top row first
  std::map<std::string, std::string> attributes;       // the header's string attributes
};
constexpr size_t kMaxExrChannels = 64;  // more channels than this are refused by decode_exr_channels
// Throws relief::Error "NAME: problem" on a bad or over-limit file (limits checked before any pixel
// is allocated, as for decode_image). With `pixels` false only the header is read: the channel
// names are there, their planes empty.
ExrChannels decode_exr_channels(const unsigned char* data, size_t size, const std::string& name,
                                const ImageLimits& limits = {}, bool pixels = true);
ExrChannels read_exr_channels(const std::string& path, const ImageLimits& limits = {}, bool pixels = true);

}  // namespace relief
