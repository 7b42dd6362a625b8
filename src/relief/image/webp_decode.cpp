#include "relief/image/webp_decode.h"

#include <webp/decode.h>

#include <cstring>

#include "relief/error.h"

namespace relief {

namespace {

// libwebp's VP8StatusCode in words.
const char* status_text(VP8StatusCode status) {
  switch (status) {
    case VP8_STATUS_OK: return "ok";
    case VP8_STATUS_OUT_OF_MEMORY: return "out of memory";
    case VP8_STATUS_INVALID_PARAM: return "invalid parameter";
    case VP8_STATUS_BITSTREAM_ERROR: return "corrupt bitstream";
    case VP8_STATUS_UNSUPPORTED_FEATURE: return "unsupported feature";
    case VP8_STATUS_SUSPENDED: return "decoding suspended";
    case VP8_STATUS_USER_ABORT: return "decoding aborted";
    case VP8_STATUS_NOT_ENOUGH_DATA: return "truncated data";
  }
  return "unknown error";
}

}  // namespace

bool has_webp_magic(const unsigned char* data, size_t size) {
  return size >= 12 && std::memcmp(data, "RIFF", 4) == 0 && std::memcmp(data + 8, "WEBP", 4) == 0;
}

RawImage decode_webp(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  if (!has_webp_magic(data, size)) throw file_error(name, "not a WebP file (no RIFF/WEBP header)");
  WebPDecoderConfig config;
  if (!WebPInitDecoderConfig(&config)) throw file_error(name, "cannot decode WebP: libwebp version mismatch");
  // The header alone: size, alpha, animation (no pixel is allocated here).
  const VP8StatusCode header = WebPGetFeatures(data, size, &config.input);
  if (header != VP8_STATUS_OK) throw file_error(name, std::string("cannot decode WebP header: ") + status_text(header));
  if (config.input.has_animation) throw file_error(name, "animated WebP images are not supported");
  check_image_dimensions(config.input.width, config.input.height, name, limits);

  RawImage img;
  img.width = config.input.width;
  img.height = config.input.height;
  img.channels = config.input.has_alpha ? 4 : 3;
  img.format = PixelFormat::U8;
  img.source_bits = 8;
  img.data.resize(pixel_bytes(img.format, img.width, img.height, img.channels));
  // Decode straight into relief's buffer (libwebp allocates nothing for the output).
  config.output.colorspace = img.channels == 4 ? MODE_RGBA : MODE_RGB;
  config.output.is_external_memory = 1;
  config.output.u.RGBA.rgba = img.data.data();
  config.output.u.RGBA.stride = img.width * img.channels;
  config.output.u.RGBA.size = img.data.size();
  const VP8StatusCode status = WebPDecode(data, size, &config);
  WebPFreeDecBuffer(&config.output);
  if (status != VP8_STATUS_OK) throw file_error(name, std::string("cannot decode WebP: ") + status_text(status));
  return img;
}

}  // namespace relief
