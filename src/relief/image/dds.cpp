#include "relief/image/dds.h"

#include <cstring>

#include "relief/error.h"

namespace relief {

namespace {

constexpr uint32_t kHeaderSize = 124, kPixelFormatSize = 32, kDx10Size = 20;
constexpr uint32_t kDdpfFourCC = 0x4;
constexpr uint32_t kDdsdCaps = 0x1, kDdsdHeight = 0x2, kDdsdWidth = 0x4, kDdsdPixelFormat = 0x1000,
                   kDdsdMipMapCount = 0x20000, kDdsdLinearSize = 0x80000, kDdsdDepth = 0x800000;
constexpr uint32_t kDdsCapsTexture = 0x1000;
constexpr uint32_t kCaps2Cubemap = 0x200, kCaps2Volume = 0x200000;
constexpr uint32_t kDimensionTexture2D = 3, kMiscTextureCube = 0x4;

uint32_t le32(const unsigned char* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
void put32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s += char((v >> (8 * i)) & 0xff);
}
constexpr uint32_t fourcc(const char (&c)[5]) {
  return uint32_t(uint8_t(c[0])) | uint32_t(uint8_t(c[1])) << 8 | uint32_t(uint8_t(c[2])) << 16 | uint32_t(uint8_t(c[3])) << 24;
}
std::string fourcc_text(uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    char c = char((v >> (8 * i)) & 0xff);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

}  // namespace

bool has_dds_magic(const unsigned char* data, size_t size) { return size >= 4 && std::memcmp(data, "DDS ", 4) == 0; }

RawImage decode_dds(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  if (!has_dds_magic(data, size)) throw file_error(name, "not a DDS file (no 'DDS ' magic)");
  if (size < 4 + kHeaderSize)
    throw file_error(name, "DDS header is truncated: " + std::to_string(size) + " bytes, the header alone needs 128");
  const unsigned char* h = data + 4;
  if (le32(h) != kHeaderSize) throw file_error(name, "DDS header size is " + std::to_string(le32(h)) + ", not 124");
  if (le32(h + 72) != kPixelFormatSize)
    throw file_error(name, "DDS pixel format size is " + std::to_string(le32(h + 72)) + ", not 32");
  const uint32_t flags = le32(h + 4), height = le32(h + 8), width = le32(h + 12), depth = le32(h + 20);
  const uint32_t pf_flags = le32(h + 76), code = le32(h + 80), caps2 = le32(h + 108);
  (void)kDdsdCaps, (void)kDdsdPixelFormat, (void)kDdsdMipMapCount, (void)kDdsdLinearSize, (void)kDdsCapsTexture;
  if (!(flags & kDdsdWidth) || !(flags & kDdsdHeight)) throw file_error(name, "DDS header lacks the width/height flags");
  if (caps2 & kCaps2Cubemap) throw file_error(name, "DDS cube maps are not supported");
  if ((caps2 & kCaps2Volume) || ((flags & kDdsdDepth) && depth > 1)) throw file_error(name, "DDS volume textures are not supported");
  if (!(pf_flags & kDdpfFourCC))
    throw file_error(name, "DDS format without a FourCC (uncompressed RGB) is not supported; relief reads BC4 and BC5");
  int channels = 0;
  size_t offset = 4 + kHeaderSize;
  if (code == fourcc("DX10")) {
    if (size < offset + kDx10Size) throw file_error(name, "DDS DX10 header is truncated");
    const unsigned char* x = data + offset;
    const uint32_t format = le32(x), dimension = le32(x + 4), misc = le32(x + 8), array = le32(x + 12);
    offset += kDx10Size;
    if (format == kDxgiFormatBc5Unorm || format == kDxgiFormatBc5Typeless) channels = 2;
    else if (format == kDxgiFormatBc4Unorm || format == kDxgiFormatBc4Typeless) channels = 1;
    else if (format == kDxgiFormatBc5Snorm || format == kDxgiFormatBc4Snorm)
      throw file_error(name, "DDS DXGI format " + std::to_string(format) + " (signed BC4/BC5) is not supported; relief reads BC4_UNORM and BC5_UNORM");
    else
      throw file_error(name, "DDS DXGI format " + std::to_string(format) + " is not supported; relief reads BC5_UNORM (83) and BC4_UNORM (80)");
    if (dimension != kDimensionTexture2D) throw file_error(name, "DDS resource dimension " + std::to_string(dimension) + " is not a 2D texture");
    if (misc & kMiscTextureCube) throw file_error(name, "DDS cube maps are not supported");
    if (array != 1) throw file_error(name, "DDS texture arrays (arraySize " + std::to_string(array) + ") are not supported");
  } else if (code == fourcc("ATI2") || code == fourcc("BC5U")) {
    channels = 2;
  } else if (code == fourcc("ATI1") || code == fourcc("BC4U")) {
    channels = 1;
  } else {
    throw file_error(name, "DDS format '" + fourcc_text(code) + "' is not supported; relief reads BC5 (ATI2, BC5U, DXGI 83) and BC4");
  }
  check_image_dimensions(int64_t(width), int64_t(height), name, limits);
  const PixelFormat format = channels == 2 ? PixelFormat::BC5 : PixelFormat::BC4;
  const size_t need = pixel_bytes(format, int(width), int(height), channels);
  if (need > size - offset)
    throw file_error(name, "DDS data is truncated: " + std::to_string(width) + "x" + std::to_string(height) + " " +
                               (channels == 2 ? "BC5" : "BC4") + " needs " + std::to_string(need) + " bytes of blocks, the file has " +
                               std::to_string(size - offset));
  RawImage img;
  img.width = int(width);
  img.height = int(height);
  img.channels = channels;
  img.format = format;
  img.source_bits = 8;
  img.data.assign(data + offset, data + offset + need);
  return img;
}

std::string encode_dds(int width, int height, int channels, const uint8_t* blocks, size_t block_bytes) {
  std::string s = "DDS ";
  put32(s, kHeaderSize);
  put32(s, kDdsdCaps | kDdsdHeight | kDdsdWidth | kDdsdPixelFormat | kDdsdLinearSize);
  put32(s, uint32_t(height));
  put32(s, uint32_t(width));
  put32(s, uint32_t(block_bytes));  // linear size of the top level
  put32(s, 0);                      // depth
  put32(s, 1);                      // mip levels
  for (int i = 0; i < 11; ++i) put32(s, 0);
  put32(s, kPixelFormatSize);
  put32(s, kDdpfFourCC);
  put32(s, fourcc("DX10"));
  for (int i = 0; i < 5; ++i) put32(s, 0);
  put32(s, kDdsCapsTexture);
  for (int i = 0; i < 4; ++i) put32(s, 0);
  put32(s, channels == 1 ? kDxgiFormatBc4Unorm : kDxgiFormatBc5Unorm);
  put32(s, kDimensionTexture2D);
  put32(s, 0);
  put32(s, 1);
  put32(s, 0);
  s.append(reinterpret_cast<const char*>(blocks), block_bytes);
  return s;
}

}  // namespace relief
