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
#include <stb_image.h>
#include <stb_image_write.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "relief/error.h"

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

void check_dimensions(int w, int h, const std::string& name) {
  if (w <= 0 || h <= 0) throw file_error(name, "image has no pixels");
  if (w > kMaxImageDimension || h > kMaxImageDimension)
    throw file_error(name, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", larger than the limit of " +
                               std::to_string(kMaxImageDimension) + " pixels per side");
}

// OpenEXR reads from memory through this stream (the library only offers file streams itself).
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const unsigned char* data, size_t size, const std::string& name)
      : Imf::IStream(name.c_str()), data_(data), size_(size) {}
  bool read(char c[], int n) override {
    if (n < 0 || pos_ + size_t(n) > size_) throw file_error(fileName(), "EXR data is truncated");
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

Image decode_exr(const unsigned char* data, size_t size, const std::string& name) {
  try {
    MemoryIStream stream(data, size, name);
    Imf::RgbaInputFile file(stream);
    Imath::Box2i dw = file.dataWindow();
    int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    check_dimensions(w, h, name);
    Imf::Array2D<Imf::Rgba> px(h, w);
    file.setFrameBuffer(&px[0][0] - dw.min.x - size_t(dw.min.y) * w, 1, w);
    file.readPixels(dw.min.y, dw.max.y);
    Image img(w, h, 4);
    img.source_bits = 32;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Imf::Rgba& p = px[y][x];
        img.at(x, y, 0) = p.r;
        img.at(x, y, 1) = p.g;
        img.at(x, y, 2) = p.b;
        img.at(x, y, 3) = p.a;
      }
    return img;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    throw file_error(name, "cannot decode EXR: " + msg);
  }
}

}  // namespace

Image decode_image(const unsigned char* data, size_t size, const std::string& name) {
  if (size == 0) throw file_error(name, "image data is empty");
  if (has_exr_magic(data, size)) return decode_exr(data, size, name);
  if (size > size_t(INT32_MAX)) throw file_error(name, "image data is larger than 2 GiB");
  int len = static_cast<int>(size);
  int w = 0, h = 0, comp = 0;
  // Read the header first so that absurd dimensions are refused before any allocation.
  if (!stbi_info_from_memory(data, len, &w, &h, &comp))
    throw file_error(name, std::string("cannot decode image: ") + (stbi_failure_reason() ? stbi_failure_reason() : "unknown format"));
  check_dimensions(w, h, name);
  Image img;
  img.width = w;
  img.height = h;
  img.channels = comp;
  img.pixels.resize(size_t(w) * h * comp);
  if (stbi_is_hdr_from_memory(data, len)) {
    float* p = stbi_loadf_from_memory(data, len, &w, &h, &comp, 0);
    if (!p) throw file_error(name, std::string("cannot decode image: ") + stbi_failure_reason());
    std::memcpy(img.pixels.data(), p, img.pixels.size() * sizeof(float));
    stbi_image_free(p);
    img.source_bits = 32;
  } else if (stbi_is_16_bit_from_memory(data, len)) {
    stbi_us* p = stbi_load_16_from_memory(data, len, &w, &h, &comp, 0);
    if (!p) throw file_error(name, std::string("cannot decode image: ") + stbi_failure_reason());
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = p[i] / 65535.f;
    stbi_image_free(p);
    img.source_bits = 16;
  } else {
    stbi_uc* p = stbi_load_from_memory(data, len, &w, &h, &comp, 0);
    if (!p) throw file_error(name, std::string("cannot decode image: ") + stbi_failure_reason());
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = p[i] / 255.f;
    stbi_image_free(p);
    img.source_bits = 8;
  }
  return img;
}

Image read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw file_error(path, "no such file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw file_error(path, "cannot open file");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return decode_image(bytes.data(), bytes.size(), path);
}

namespace {

// Writes through a temporary name and renames, so the requested file is never half-written.
template <class WriteFn>
void write_atomically(const std::string& path, WriteFn&& write) {
  std::string tmp = path + ".partial";
  write(tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw file_error(path, "cannot write file");
  }
}

}  // namespace

void write_png(const std::string& path, const Image& image) {
  if (image.channels < 1 || image.channels > 4) throw file_error(path, "PNG needs 1 to 4 channels");
  std::vector<unsigned char> bytes(image.pixels.size());
  for (size_t i = 0; i < bytes.size(); ++i) {
    float v = std::isfinite(image.pixels[i]) ? std::clamp(image.pixels[i], 0.f, 1.f) : 0.f;
    bytes[i] = static_cast<unsigned char>(std::lround(v * 255.f));
  }
  write_atomically(path, [&](const std::string& tmp) {
    if (!stbi_write_png(tmp.c_str(), image.width, image.height, image.channels, bytes.data(), image.width * image.channels))
      throw file_error(path, "cannot write PNG");
  });
}

void write_exr(const std::string& path, const std::vector<ExrLayer>& layers, uint64_t samples_per_pixel) {
  if (layers.empty() || !layers[0].image) throw file_error(path, "nothing to write");
  const int w = layers[0].image->width, h = layers[0].image->height;
  try {
    write_atomically(path, [&](const std::string& tmp) {
      Imf::Header header(w, h);
      header.compression() = Imf::ZIP_COMPRESSION;
      header.insert("software", Imf::StringAttribute("relief"));
      if (samples_per_pixel) header.insert("relief:spp", Imf::StringAttribute(std::to_string(samples_per_pixel)));
      Imf::FrameBuffer fb;
      for (const ExrLayer& layer : layers) {
        const Image& img = *layer.image;
        if (img.width != w || img.height != h) throw file_error(path, "EXR layers differ in size");
        static const char* rgba[] = {"R", "G", "B", "A"};
        static const char* uv[] = {"U", "V"};
        for (int c = 0; c < img.channels; ++c) {
          std::string suffix = img.channels == 1 ? "" : (img.channels == 2 ? uv[c] : rgba[c]);
          std::string cname = layer.name.empty() ? suffix : (suffix.empty() ? layer.name : layer.name + "." + suffix);
          if (cname.empty()) cname = "Y";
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
