#include "relief/image/image.h"

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfStringAttribute.h>
#include <png.h>
#include <stb_image.h>
#include <turbojpeg.h>
#include <stb_image_write.h>

#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <algorithm>

#include "relief/error.h"
#include "relief/image/bc5.h"
#include "relief/image/dds.h"
#include "relief/image/file_io.h"
#include "relief/image/webp_decode.h"

namespace relief {

Vec3f Image::rgb(int x, int y) const {
  const float* p = &pixels[(size_t(y) * width + x) * channels];
  if (channels >= 3) return {p[0], p[1], p[2]};
  return Vec3f(p[0]);
}

float srgb_to_linear(float v) {
  // IEC 61966-2-1 piecewise transfer function.
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.f, 1.f);
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

namespace {

bool has_exr_magic(const unsigned char* data, size_t size) {
  return size >= 4 && data[0] == 0x76 && data[1] == 0x2f && data[2] == 0x31 && data[3] == 0x01;
}

void check_dimensions(int64_t w, int64_t h, const std::string& name, const ImageLimits& limits) {
  if (w <= 0 || h <= 0) throw file_error(name, "image has no pixels");
  if (w > limits.max_dimension || h > limits.max_dimension)
    throw file_error(name, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", larger than the limit of " +
                               std::to_string(limits.max_dimension) + " pixels per side");
  // w, h < 2^31 here, so the product fits in 64 bits.
  if (uint64_t(w) * uint64_t(h) > limits.max_pixels)
    throw file_error(name, "image is " + std::to_string(w) + "x" + std::to_string(h) + " (" +
                               std::to_string(uint64_t(w) * uint64_t(h)) + " pixels), larger than the limit of " +
                               std::to_string(limits.max_pixels) + " pixels");
}

// OpenEXR reads from memory through this stream (the library only offers file streams itself).
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const unsigned char* data, size_t size, const std::string& name)
      : Imf::IStream(name.c_str()), data_(data), size_(size) {}
  bool read(char c[], int n) override {
    if (n < 0 || pos_ > size_ || size_t(n) > size_ - pos_) throw file_error(fileName(), "EXR data is truncated");
    std::memcpy(c, data_ + pos_, size_t(n));
    pos_ += size_t(n);
    return pos_ < size_;
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = pos; }
  void clear() override {}

 private:
  const unsigned char* data_;
  size_t size_;
  size_t pos_ = 0;
};

// The value size of the fixed-size attribute types of the OpenEXR file layout (openexr.com,
// "OpenEXR File Layout", attribute types); 0 for the others. OpenEXR reads these by their own size
// whatever an attribute's length field says, so a header whose length disagrees would be parsed
// differently by OpenEXR than by the walk below.
size_t exr_fixed_attribute_size(const std::string& type) {
  static const std::pair<const char*, size_t> kSizes[] = {
      {"box2i", 16}, {"box2f", 16},         {"chromaticities", 32}, {"compression", 1}, {"double", 8},
      {"envmap", 1}, {"float", 4},          {"int", 4},             {"keycode", 28},    {"lineOrder", 1},
      {"m33f", 36},  {"m33d", 72},          {"m44f", 64},           {"m44d", 128},      {"rational", 8},
      {"tiledesc", 9}, {"timecode", 8},     {"v2i", 8},             {"v2f", 8},         {"v2d", 16},
      {"v3i", 12},   {"v3f", 12},           {"v3d", 24},            {"deepImageState", 1}};
  for (const auto& [t, n] : kSizes)
    if (type == t) return n;
  return 0;
}

// Walks the EXR header(s) (attribute list: name\0 type\0 int32 size, value; an empty name ends a
// header; multi-part files have several headers and an empty one after the last) and checks every
// dataWindow against the limits before OpenEXR sees the file (it sizes its tables from it). Every
// attribute must also be one OpenEXR parses exactly as this walk does: fixed-size types of their
// size, and the types OpenEXR reads by their contents (a channel list, a preview, a string vector,
// a float vector) filling exactly their declared length. Otherwise OpenEXR would read the next
// attribute from the wrong bytes, e.g. a string length of gigabytes, and allocate it (a fuzzer
// found a 752-byte render part with a 40-byte displayWindow that did so).
void check_exr_headers(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  auto truncated = [&]() { return file_error(name, "EXR header is truncated"); };
  if (size < 8) throw truncated();
  uint32_t version;
  std::memcpy(&version, data + 4, 4);
  const bool multipart = (version & 0x1000) != 0;
  constexpr size_t max_name = 255;
  size_t pos = 8;
  // A NUL-terminated name of at most max_name characters starting at `at` (< end); returns the
  // position after its NUL.
  auto name_end = [&](size_t at, size_t end) {
    if (at >= end) throw truncated();
    const void* nul = std::memchr(data + at, 0, std::min(end - at, max_name + 1));
    if (!nul) throw end - at <= max_name ? truncated() : file_error(name, "EXR header has an overlong attribute name");
    return size_t(static_cast<const unsigned char*>(nul) - data) + 1;
  };
  auto read_string = [&]() {
    const size_t next = name_end(pos, size);
    std::string s(reinterpret_cast<const char*>(data + pos));
    pos = next;
    return s;
  };
  auto bad_attribute = [&](const std::string& attr, const std::string& type, int32_t length, size_t fixed) {
    const std::string what = "EXR attribute " + attr + " (" + type + ") ";
    if (fixed != 0)
      return file_error(name, what + "is " + std::to_string(length) + " bytes, not " + std::to_string(fixed));
    return file_error(name, what + "does not fill its " + std::to_string(length) + " bytes as its type says");
  };
  // Whether the value [at, at + length) of a variable-size type parses to exactly its length.
  auto fills_exactly = [&](const std::string& type, size_t at, size_t length) {
    const size_t end = at + length;
    auto u32 = [&](size_t p) {
      uint32_t v;
      std::memcpy(&v, data + p, 4);
      return v;
    };
    if (type == "chlist") {
      // Entries name\0 + 16 bytes (pixel type, pLinear and reserved, x and y sampling), then \0.
      for (size_t p = at;;) {
        if (p >= end) return false;
        if (data[p] == 0) return p + 1 == end;
        p = name_end(p, end);
        if (end - std::min(end, p) < 16) return false;
        p += 16;
      }
    }
    if (type == "preview") {  // width, height (uint32), then 4 bytes per pixel
      if (length < 8) return false;
      const uint64_t pixels = uint64_t(u32(at)) * u32(at + 4);  // < 2^64
      return pixels <= (length - 8) / 4 && pixels * 4 + 8 == length;
    }
    if (type == "stringvector") {  // (int32 length, characters) repeated
      for (size_t p = at; p < end;) {
        if (end - p < 4) return false;
        const uint32_t n = u32(p);
        p += 4;
        if (n > end - p) return false;
        p += n;
      }
      return true;
    }
    if (type == "floatvector") return length % 4 == 0;
    return true;  // strings and other types are read by their length
  };
  bool any_window = false;
  for (int header = 0; header < 1 << 16; ++header) {
    if (pos >= size) throw truncated();
    if (multipart && header > 0 && data[pos] == 0) break;  // the empty header after the last part
    for (;;) {
      if (pos >= size) throw truncated();
      std::string attr = read_string();
      if (attr.empty()) break;
      std::string type = read_string();
      if (size - pos < 4) throw truncated();
      int32_t length;
      std::memcpy(&length, data + pos, 4);
      pos += 4;
      if (length < 0 || size_t(length) > size - pos) throw truncated();
      if (attr == "dataWindow") {
        if (type != "box2i" || length != 16) throw file_error(name, "EXR dataWindow is not a box2i");
        int32_t box[4];
        std::memcpy(box, data + pos, 16);
        check_dimensions(int64_t(box[2]) - box[0] + 1, int64_t(box[3]) - box[1] + 1, name, limits);
        any_window = true;
      }
      if (attr == "tiles") {
        // tiledesc: xSize, ySize (uint32), mode; OpenEXR allocates whole tiles.
        if (type != "tiledesc" || length != 9) throw file_error(name, "EXR tiles attribute is not a tiledesc");
        uint32_t tile[2];
        std::memcpy(tile, data + pos, 8);
        if (tile[0] == 0 || tile[1] == 0 || tile[0] > uint32_t(limits.max_dimension) ||
            tile[1] > uint32_t(limits.max_dimension) || uint64_t(tile[0]) * tile[1] > limits.max_pixels)
          throw file_error(name, "EXR tiles are " + std::to_string(tile[0]) + "x" + std::to_string(tile[1]) +
                                     ", larger than the limit");
      }
      const size_t fixed = exr_fixed_attribute_size(type);
      if ((fixed != 0 && size_t(length) != fixed) || (fixed == 0 && !fills_exactly(type, pos, size_t(length))))
        throw bad_attribute(attr, type, length, fixed);
      pos += size_t(length);
    }
    if (!multipart) break;
  }
  if (!any_window) throw file_error(name, "EXR header has no dataWindow");
}

// A RawImage of width x height x channels texels in `format`, its bytes allocated (zero).
RawImage raw_image(int w, int h, int channels, PixelFormat format) {
  RawImage img;
  img.width = w;
  img.height = h;
  img.channels = channels;
  img.format = format;
  img.source_bits = format == PixelFormat::F32 ? 32 : format == PixelFormat::U16 ? 16 : 8;
  img.data.resize(pixel_bytes(format, w, h, channels));
  return img;
}

// A data window's width and height, refused (check_dimensions) outside the limits.
struct WindowSize {
  int width, height;
};
WindowSize checked_window_size(const Imath::Box2i& dw, const std::string& name, const ImageLimits& limits) {
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
  check_dimensions(w, h, name, limits);
  return {int(w), int(h)};
}

// An OpenEXR exception as relief's one-line error "NAME: cannot decode EXR: what" (OpenEXR's
// messages can span lines).
[[noreturn]] void throw_exr_error(const std::string& name, const std::exception& e) {
  std::string msg = e.what();
  for (char& c : msg)
    if (c == '\n' || c == '\r') c = ' ';
  throw file_error(name, "cannot decode EXR: " + msg);
}

RawImage decode_exr(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  check_exr_headers(data, size, name, limits);
  try {
    // R, G, B (and A) or Y (and A) are read as 32-bit floats, whatever the file stores (half, float
    // or uint): full precision. R and G alone (two-channel normal maps) give two channels.
    // Luminance/chroma files (RY, BY) go through the RGBA interface, which converts them.
    MemoryIStream probe_stream(data, size, name);
    Imf::InputFile probe(probe_stream);
    const Imf::ChannelList& list = probe.header().channels();
    auto has = [&](const char* c) { return list.findChannel(c) != nullptr; };
    std::vector<const char*> names;
    if (!has("RY") && !has("BY")) {
      if (has("R") && has("G") && has("B")) names = {"R", "G", "B"};
      else if (has("R") && has("G")) names = {"R", "G"};
      else if (has("Y") && !has("R") && !has("G") && !has("B")) names = {"Y"};
      if (!names.empty() && has("A") && names.size() != 2) names.push_back("A");
    }
    if (!names.empty()) {
      Imath::Box2i dw = probe.header().dataWindow();
      const auto [w, h] = checked_window_size(dw, name, limits);
      const int c = int(names.size());
      RawImage img = raw_image(w, h, c, PixelFormat::F32);
      float* px = reinterpret_cast<float*>(img.data.data());
      Imf::FrameBuffer fb;
      const size_t xs = sizeof(float) * size_t(c), ys = xs * size_t(w);
      char* base = reinterpret_cast<char*>(px) - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) - ptrdiff_t(dw.min.y) * ptrdiff_t(ys);
      for (int k = 0; k < c; ++k) fb.insert(names[k], Imf::Slice(Imf::FLOAT, base + sizeof(float) * k, xs, ys, 1, 1, 0.0));
      probe.setFrameBuffer(fb);
      probe.readPixels(dw.min.y, dw.max.y);
      return img;
    }
    MemoryIStream stream(data, size, name);
    Imf::RgbaInputFile file(stream);
    Imath::Box2i dw = file.dataWindow();
    const auto [w, h] = checked_window_size(dw, name, limits);
    Imf::Array2D<Imf::Rgba> px(h, w);
    file.setFrameBuffer(&px[0][0] - dw.min.x - ptrdiff_t(dw.min.y) * w, 1, size_t(w));
    file.readPixels(dw.min.y, dw.max.y);
    RawImage img = raw_image(w, h, 4, PixelFormat::F32);
    float* out = reinterpret_cast<float*>(img.data.data());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Imf::Rgba& p = px[y][x];
        float* o = out + (size_t(y) * w + x) * 4;
        o[0] = p.r, o[1] = p.g, o[2] = p.b, o[3] = p.a;
      }
    return img;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw_exr_error(name, e);
  }
}

// stb_image reads PNG/JPEG/HDR/TGA/BMP for relief; the other formats it knows (GIF, PSD, PIC, PNM)
// are refused by their magic so that their decoders never see untrusted bytes.
const char* unsupported_format(const unsigned char* data, size_t size) {
  auto starts = [&](const char* magic, size_t n) { return size >= n && std::memcmp(data, magic, n) == 0; };
  if (starts("GIF8", 4)) return "GIF";
  if (starts("8BPS", 4)) return "PSD";
  if (starts("\x53\x80\xF6\x34", 4)) return "PIC";
  if (size >= 2 && data[0] == 'P' && (data[1] == '5' || data[1] == '6')) return "PNM";
  return nullptr;
}

// PNG: the IHDR chunk must come first (signature, length 13, "IHDR", width, height, big-endian).
// Read here because stb_image refuses images over 2^30 bytes without saying how large they are.
void check_png_header(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size < 24 || std::memcmp(data, signature, 8) != 0 || std::memcmp(data + 12, "IHDR", 4) != 0) return;
  auto be32 = [&](size_t at) {
    return uint32_t(data[at]) << 24 | uint32_t(data[at + 1]) << 16 | uint32_t(data[at + 2]) << 8 | uint32_t(data[at + 3]);
  };
  check_dimensions(be32(16), be32(20), name, limits);
  // Every chunk must fit in the file (PNG spec §5.3: length, type, data, CRC). stb_image trusts an
  // IDAT's length and grows its buffer to it before reading: a 343-byte file claiming a 1 GiB
  // IDAT asked for 2 GiB (tests/regressions/png_idat_length_overflow.png).
  for (size_t at = 8; at + 12 <= size;) {
    const uint64_t length = be32(at);
    if (length > size - at - 12)
      throw file_error(name, "PNG chunk at byte " + std::to_string(at) + " claims " + std::to_string(length) +
                                 " bytes but the file ends before that");
    if (std::memcmp(data + at + 4, "IEND", 4) == 0) break;
    at += 12 + size_t(length);
  }
}

// Radiance HDR: stb_image's run-length decoder loops forever on a run of length 0 and on data
// that ends inside a scanline (it reads zeros past the end). Walks the scanlines the way stb
// does and refuses both before stb decodes. (The header is tokenised exactly like
// stbi__hdr_gettoken: lines of up to 1023 characters, the rest of a longer line skipped.)
void check_hdr_runs(const unsigned char* data, size_t size, int width, int height, const std::string& name) {
  size_t pos = 0;
  auto eof = [&]() { return pos >= size; };
  auto get8 = [&]() -> int { return pos < size ? data[pos++] : 0; };
  auto token = [&]() {
    std::string t;
    char c = char(get8());
    while (!eof() && c != '\n') {
      t += c;
      if (t.size() == 1023) {
        while (!eof() && get8() != '\n') {
        }
        break;
      }
      c = char(get8());
    }
    return t;
  };
  token();  // #?RADIANCE
  // stb reads tokens as C strings: a line that starts with a NUL byte ends the header as an empty
  // line does (tests/regressions/hdr_nul_header_line.hdr).
  for (;;) {
    const std::string t = token();
    if (t.empty() || t[0] == '\0') break;
  }
  token();  // -Y height +X width
  if (width < 8 || width >= 32768) return;  // flat pixels: stb's loops are bounded
  for (int j = 0; j < height; ++j) {
    const int c1 = get8(), c2 = get8(), hi = get8();
    if (c1 != 2 || c2 != 2 || (hi & 0x80)) return;  // not run-length encoded: flat from here on
    if (((hi << 8) | get8()) != width) return;      // stb reports the error itself
    for (int k = 0; k < 4; ++k) {
      for (int i = 0; i < width;) {
        if (eof()) throw file_error(name, "HDR data is truncated");
        int count = get8();
        const bool run = count > 128;
        if (run) count -= 128;
        if (count == 0) throw file_error(name, "HDR data has a run of length 0");
        if (count > width - i) return;  // stb reports the error itself
        if (run) get8();
        else pos += std::min<size_t>(size_t(count), size - pos);  // literal bytes (zeros past the end)
        i += count;
      }
    }
  }
}

bool has_jpeg_magic(const unsigned char* data, size_t size) {
  return size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
}

// JPEG goes through libjpeg-turbo rather than stb_image: the fuzzer found stb's baseline Huffman
// decoder reading outside its tables on a corrupt file (tests/regressions/stb_jpeg_huffman_overflow.jpg).
// Warnings (corrupt data that libjpeg would paper over) are errors: never a silent wrong picture.
RawImage decode_jpeg(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) throw file_error(name, "cannot decode JPEG: libjpeg-turbo failed to start");
  int w = 0, h = 0, subsampling = 0, colorspace = 0;
  if (size > ULONG_MAX ||
      tjDecompressHeader3(tj.get(), data, (unsigned long)size, &w, &h, &subsampling, &colorspace) != 0)
    throw file_error(name, std::string("cannot decode JPEG: ") + tjGetErrorStr2(tj.get()));
  check_dimensions(w, h, name, limits);
  const int channels = colorspace == TJCS_GRAY ? 1 : 3;
  RawImage img = raw_image(w, h, channels, PixelFormat::U8);
  if (tjDecompress2(tj.get(), data, (unsigned long)size, img.data.data(), w, 0, h, channels == 1 ? TJPF_GRAY : TJPF_RGB,
                    TJFLAG_ACCURATEDCT | TJFLAG_STOPONWARNING) != 0)
    throw file_error(name, std::string("cannot decode JPEG: ") + tjGetErrorStr2(tj.get()));
  return img;
}

std::string stb_reason() {
  const char* r = stbi_failure_reason();
  return std::string("cannot decode image: ") + (r ? r : "unknown format");
}

}  // namespace

RawImage decode_image_raw(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  if (data == nullptr || size == 0) throw file_error(name, "image data is empty");
  if (has_exr_magic(data, size)) return decode_exr(data, size, name, limits);
  if (has_jpeg_magic(data, size)) return decode_jpeg(data, size, name, limits);
  if (has_dds_magic(data, size)) return decode_dds(data, size, name, limits);
  if (has_webp_magic(data, size)) return decode_webp(data, size, name, limits);
  if (size > size_t(INT32_MAX)) throw file_error(name, "image data is larger than 2 GiB");
  const int len = static_cast<int>(size);
  if (const char* format = unsupported_format(data, size))
    throw file_error(name, std::string("cannot decode image: ") + format + " images are not supported");
  check_png_header(data, size, name, limits);
  int w = 0, h = 0, comp = 0;
  // Read the header first so that absurd dimensions are refused before any allocation.
  if (!stbi_info_from_memory(data, len, &w, &h, &comp)) throw file_error(name, stb_reason());
  check_dimensions(w, h, name, limits);
  const bool hdr = stbi_is_hdr_from_memory(data, len) != 0;
  if (hdr) check_hdr_runs(data, size, w, h, name);
  if (comp < 1 || comp > 4) throw file_error(name, "image has " + std::to_string(comp) + " channels");
  // The decoders report the size again; anything but the header's values is refused (the copies
  // below read exactly w * h * comp values).
  auto same_shape = [&](int w2, int h2, int c2) {
    if (w2 != w || h2 != h || c2 != comp) throw file_error(name, "cannot decode image: inconsistent header");
  };
  RawImage img;
  int w2 = 0, h2 = 0, c2 = 0;
  if (hdr) {
    float* p = stbi_loadf_from_memory(data, len, &w2, &h2, &c2, 0);
    if (!p) throw file_error(name, stb_reason());
    std::unique_ptr<float, void (*)(void*)> hold(p, stbi_image_free);
    same_shape(w2, h2, c2);
    img = raw_image(w, h, comp, PixelFormat::F32);
    std::memcpy(img.data.data(), p, img.data.size());
  } else if (stbi_is_16_bit_from_memory(data, len)) {
    // 16-bit PNG: every bit kept (stbi_load_16 returns the file's samples unscaled).
    stbi_us* p = stbi_load_16_from_memory(data, len, &w2, &h2, &c2, 0);
    if (!p) throw file_error(name, stb_reason());
    std::unique_ptr<stbi_us, void (*)(void*)> hold(p, stbi_image_free);
    same_shape(w2, h2, c2);
    img = raw_image(w, h, comp, PixelFormat::U16);
    std::memcpy(img.data.data(), p, img.data.size());
  } else {
    stbi_uc* p = stbi_load_from_memory(data, len, &w2, &h2, &c2, 0);
    if (!p) throw file_error(name, stb_reason());
    std::unique_ptr<stbi_uc, void (*)(void*)> hold(p, stbi_image_free);
    same_shape(w2, h2, c2);
    img = raw_image(w, h, comp, PixelFormat::U8);
    std::memcpy(img.data.data(), p, img.data.size());
  }
  return img;
}

Image to_float_image(const RawImage& raw) {
  Image img;
  img.width = raw.width;
  img.height = raw.height;
  img.channels = raw.channels;
  img.source_bits = raw.source_bits;
  const size_t values = size_t(raw.width) * size_t(raw.height) * size_t(raw.channels);
  img.pixels.resize(values);
  switch (raw.format) {
    case PixelFormat::U8:
      for (size_t i = 0; i < values; ++i) img.pixels[i] = raw.data[i] / 255.f;
      break;
    case PixelFormat::U16:
      for (size_t i = 0; i < values; ++i) {
        uint16_t v;
        std::memcpy(&v, raw.data.data() + 2 * i, 2);
        img.pixels[i] = v / 65535.f;
      }
      break;
    case PixelFormat::F32:
      std::memcpy(img.pixels.data(), raw.data.data(), values * sizeof(float));
      break;
    case PixelFormat::BC4:
    case PixelFormat::BC5:
      bc::bc_decode_image(raw.data.data(), raw.width, raw.height, raw.channels, img.pixels.data());
      break;
  }
  return img;
}

Image decode_image(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  return to_float_image(decode_image_raw(data, size, name, limits));
}

size_t pixel_bytes(PixelFormat format, int width, int height, int channels) {
  const size_t texels = size_t(std::max(width, 0)) * size_t(std::max(height, 0)) * size_t(std::max(channels, 0));
  switch (format) {
    case PixelFormat::U8: return texels;
    case PixelFormat::U16: return texels * 2;
    case PixelFormat::F32: return texels * 4;
    case PixelFormat::BC4:
    case PixelFormat::BC5: {
      const size_t blocks = size_t((std::max(width, 0) + 3) / 4) * size_t((std::max(height, 0) + 3) / 4);
      return blocks * (format == PixelFormat::BC4 ? 8 : 16);
    }
  }
  return 0;
}

void check_image_dimensions(int64_t width, int64_t height, const std::string& name, const ImageLimits& limits) {
  check_dimensions(width, height, name, limits);
}

namespace {
// The whole file, refused unread when it is over limits.max_file_bytes.
std::vector<unsigned char> read_file_bytes(const std::string& path, const ImageLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw file_error(path, "no such file");
  const uintmax_t bytes_on_disk = std::filesystem::file_size(path, ec);
  if (ec) throw file_error(path, "cannot read file size");
  if (bytes_on_disk > limits.max_file_bytes)
    throw file_error(path, "file is " + std::to_string(bytes_on_disk) + " bytes, larger than the limit of " +
                               std::to_string(limits.max_file_bytes) + " bytes");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw file_error(path, "cannot open file");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.size() > limits.max_file_bytes) throw file_error(path, "file grew while being read");
  return bytes;
}
}  // namespace

RawImage read_image_raw(const std::string& path, const ImageLimits& limits) {
  const std::vector<unsigned char> bytes = read_file_bytes(path, limits);
  // A .dds file goes to the DDS reader whatever its first bytes, so a bad magic says so.
  if (lower_extension(path) == ".dds") return decode_dds(bytes.data(), bytes.size(), path, limits);
  return decode_image_raw(bytes.data(), bytes.size(), path, limits);
}

Image read_image(const std::string& path, const ImageLimits& limits) { return to_float_image(read_image_raw(path, limits)); }

ExrChannels decode_exr_channels(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits,
                                bool pixels) {
  if (data == nullptr || !has_exr_magic(data, size)) throw file_error(name, "not an EXR file");
  check_exr_headers(data, size, name, limits);
  try {
    MemoryIStream stream(data, size, name);
    Imf::InputFile file(stream);
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const WindowSize size_px = checked_window_size(dw, name, limits);
    ExrChannels out;
    out.width = size_px.width;
    out.height = size_px.height;
    for (auto it = header.begin(); it != header.end(); ++it)
      if (const auto* a = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) out.attributes[it.name()] = a->value();
    // Each channel is a full float plane: the pixel limit alone would let a header with thousands
    // of channels allocate thousands of images.
    size_t channel_count = 0;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) ++channel_count;
    if (channel_count > kMaxExrChannels)
      throw file_error(name, "EXR has " + std::to_string(channel_count) + " channels, more than the limit of " +
                                 std::to_string(kMaxExrChannels));
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(float), ys = xs * size_t(out.width);
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
      // Subsampled channels have fewer samples than pixels; relief never writes them.
      if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
        throw file_error(name, std::string("EXR channel ") + c.name() + " is subsampled");
      std::vector<float>& plane = out.channels[c.name()];
      if (!pixels) continue;
      plane.assign(size_t(out.width) * out.height, 0.f);
      char* base = reinterpret_cast<char*>(plane.data()) - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) -
                   ptrdiff_t(dw.min.y) * ptrdiff_t(ys);
      fb.insert(c.name(), Imf::Slice(Imf::FLOAT, base, xs, ys, 1, 1, 0.0));
    }
    if (pixels) {
      file.setFrameBuffer(fb);
      file.readPixels(dw.min.y, dw.max.y);
    }
    return out;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw_exr_error(name, e);
  }
}

ExrChannels read_exr_channels(const std::string& path, const ImageLimits& limits, bool pixels) {
  const std::vector<unsigned char> bytes = read_file_bytes(path, limits);
  return decode_exr_channels(bytes.data(), bytes.size(), path, limits, pixels);
}


namespace {
// The 8-bit codes of an image in display space: clamped to [0,1], rounded; non-finite values are 0.
std::vector<unsigned char> png_codes(const Image& image) {
  std::vector<unsigned char> bytes(image.pixels.size());
  for (size_t i = 0; i < bytes.size(); ++i) {
    float v = std::isfinite(image.pixels[i]) ? std::clamp(image.pixels[i], 0.f, 1.f) : 0.f;
    bytes[i] = static_cast<unsigned char>(std::lround(v * 255.f));
  }
  return bytes;
}
}  // namespace

void write_png(const std::string& path, const Image& image) {
  if (image.channels < 1 || image.channels > 4) throw file_error(path, "PNG needs 1 to 4 channels");
  const std::vector<unsigned char> bytes = png_codes(image);
  write_atomically(path, [&](const std::string& tmp) {
    if (!stbi_write_png(tmp.c_str(), image.width, image.height, image.channels, bytes.data(), image.width * image.channels))
      throw file_error(path, "cannot write PNG");
  });
}

std::vector<unsigned char> encode_png(const Image& image) {
  if (image.channels < 1 || image.channels > 4 || image.empty()) throw Error("PNG needs 1 to 4 channels and pixels");
  const std::vector<unsigned char> codes = png_codes(image);
  std::vector<unsigned char> out;
  // stbi_write_png writes through the same encoder (stbi_write_png_to_mem), so the bytes are the file's.
  auto append = [](void* context, void* data, int size) {
    auto* o = static_cast<std::vector<unsigned char>*>(context);
    o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  if (!stbi_write_png_to_func(append, &out, image.width, image.height, image.channels, codes.data(),
                              image.width * image.channels))
    throw Error("cannot encode PNG");
  return out;
}

std::vector<unsigned char> encode_png_fast(const Image& image) {
  if (image.channels < 1 || image.channels > 4 || image.empty()) throw Error("PNG needs 1 to 4 channels and pixels");
  const std::vector<unsigned char> codes = png_codes(image);
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error("cannot encode PNG: out of memory");
  }
  // libpng reports errors by longjmp: nothing with a destructor is made between here and the end.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("cannot encode PNG");
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t size) {
        auto* o = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(p));
        o->insert(o->end(), data, data + size);
      },
      nullptr);
  static const int kColor[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, kColor[image.channels],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // The speed settings: zlib's fastest level, one filter for every row (Sub suits rendered images).
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_write_info(png, info);
  const size_t stride = size_t(image.width) * size_t(image.channels);
  for (int y = 0; y < image.height; ++y) png_write_row(png, const_cast<png_bytep>(codes.data() + size_t(y) * stride));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

void write_png16(const std::string& path, const Image& image) {
  if (image.channels < 1 || image.channels > 4) throw file_error(path, "PNG needs 1 to 4 channels");
  std::vector<png_uint_16> samples(image.pixels.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const float v = std::isfinite(image.pixels[i]) ? std::clamp(image.pixels[i], 0.f, 1.f) : 0.f;
    samples[i] = png_uint_16(std::lround(v * 65535.f));
  }
  // libpng's simplified API: 16-bit "linear" samples are written as they are (no alpha here is
  // premultiplied: the maps written this way have 1 or 3 channels).
  static const png_uint_32 kFormat[5] = {0, PNG_FORMAT_LINEAR_Y, PNG_FORMAT_LINEAR_Y_ALPHA, PNG_FORMAT_LINEAR_RGB,
                                         PNG_FORMAT_LINEAR_RGB_ALPHA};
  write_atomically(path, [&](const std::string& tmp) {
    png_image out{};
    out.version = PNG_IMAGE_VERSION;
    out.width = png_uint_32(image.width);
    out.height = png_uint_32(image.height);
    out.format = kFormat[image.channels];
    if (!png_image_write_to_file(&out, tmp.c_str(), 0, samples.data(), 0, nullptr))
      throw file_error(path, std::string("cannot write PNG: ") + out.message);
  });
}

void write_exr(const std::string& path, const std::vector<ExrLayer>& layers, uint64_t samples_per_pixel,
               const std::vector<std::pair<std::string, std::string>>& attributes) {
  if (layers.empty() || !layers[0].image) throw file_error(path, "nothing to write");
  const int w = layers[0].image->width, h = layers[0].image->height;
  try {
    write_atomically(path, [&](const std::string& tmp) {
      Imf::Header header(w, h);
      header.compression() = Imf::ZIP_COMPRESSION;
      header.insert("software", Imf::StringAttribute("relief"));
      if (samples_per_pixel) header.insert("relief:spp", Imf::StringAttribute(std::to_string(samples_per_pixel)));
      for (const auto& [key, value] : attributes) header.insert(key, Imf::StringAttribute(value));
      Imf::FrameBuffer fb;
      for (const ExrLayer& layer : layers) {
        const Image& img = *layer.image;
        if (img.width != w || img.height != h) throw file_error(path, "EXR layers differ in size");
        static const char* rgba[] = {"R", "G", "B", "A"};
        static const char* uv[] = {"U", "V"};
        for (int c = 0; c < img.channels; ++c) {
          const char* suffix = img.channels == 1 ? "" : (img.channels == 2 ? uv[c] : rgba[c]);
          // Built with append (not assignment of a literal): GCC 12 sees a false -Wrestrict overlap
          // in `cname = "Y"` once this is inlined into write_atomically.
          std::string cname = layer.name;
          if (*suffix && !cname.empty()) cname.push_back('.');
          cname.append(suffix);
          if (cname.empty()) cname.push_back('Y');
          header.channels().insert(cname, Imf::Channel(Imf::FLOAT));
          fb.insert(cname, Imf::Slice(Imf::FLOAT, (char*)(img.pixels.data() + c), sizeof(float) * img.channels,
                                      sizeof(float) * img.channels * w));
        }
      }
      Imf::OutputFile file(tmp.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(h);
    });
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw file_error(path, std::string("cannot write EXR: ") + e.what());
  }
}

}  // namespace relief
