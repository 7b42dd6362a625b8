// Image decoding and writing as relief calls it: PNG 8/16-bit, JPEG (libjpeg-turbo), HDR, EXR
// round trips, and the sRGB transfer functions.
#include "relief/image/image.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "relief/error.h"
#include "test_support.h"

using namespace relief;

TEST(Image, JpegDecodesThroughLibjpegTurbo) {
  test::TempDir dir;
  const int w = 16, h = 8;
  std::vector<unsigned char> rgb(w * h * 3);
  for (int i = 0; i < w * h; ++i) rgb[3 * i] = 200, rgb[3 * i + 1] = 100, rgb[3 * i + 2] = 50;
  ASSERT_TRUE(stbi_write_jpg(dir.file("a.jpg").c_str(), w, h, 3, rgb.data(), 100));
  Image img = read_image(dir.file("a.jpg"));
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  ASSERT_EQ(img.channels, 3);
  EXPECT_EQ(img.source_bits, 8);
  // A flat colour survives quality-100 JPEG to within a couple of code values.
  EXPECT_NEAR(img.at(5, 5, 0), 200 / 255.f, 3 / 255.f);
  EXPECT_NEAR(img.at(5, 5, 1), 100 / 255.f, 3 / 255.f);
  EXPECT_NEAR(img.at(5, 5, 2), 50 / 255.f, 3 / 255.f);
}

TEST(Image, TruncatedJpegIsAnError) {
  test::TempDir dir;
  std::vector<unsigned char> rgb(64 * 64 * 3, 128);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = (unsigned char)(i * 7);
  ASSERT_TRUE(stbi_write_jpg(dir.file("a.jpg").c_str(), 64, 64, 3, rgb.data(), 90));
  std::string bytes;
  {
    std::ifstream f(dir.file("a.jpg"), std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  std::string cut = bytes.substr(0, bytes.size() / 2);
  try {
    decode_image(reinterpret_cast<const unsigned char*>(cut.data()), cut.size(), "half.jpg");
    FAIL() << "a truncated JPEG decoded silently";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("half.jpg: ", 0), 0u) << e.what();
  }
}

TEST(Image, PngRoundTripsTo8Bits) {
  test::TempDir dir;
  Image img(4, 2, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i) / 23.f;
  write_png(dir.file("a.png"), img);
  Image back = read_image(dir.file("a.png"));
  ASSERT_EQ(back.width, 4);
  EXPECT_EQ(back.source_bits, 8);
  for (size_t i = 0; i < img.pixels.size(); ++i) EXPECT_NEAR(back.pixels[i], img.pixels[i], 0.5f / 255.f + 1e-6f);
}

TEST(Image, ExrLayersRoundTrip) {
  test::TempDir dir;
  Image rgb(3, 2, 3), depth(3, 2, 1);
  for (size_t i = 0; i < rgb.pixels.size(); ++i) rgb.pixels[i] = 0.25f * float(i) + 10.f;  // beyond [0,1]
  write_exr(dir.file("a.exr"), {{"", &rgb}, {"depth", &depth}}, 16);
  Image back = read_image(dir.file("a.exr"));
  ASSERT_EQ(back.width, 3);
  EXPECT_EQ(back.source_bits, 32);
  // The RGBA reader goes through half floats: 11 bits of mantissa.
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.at(x, y, c), rgb.at(x, y, c), rgb.at(x, y, c) * 1e-3f);
}

TEST(Image, SrgbTransferRoundTrips) {
  for (float v : {0.f, 0.001f, 0.04f, 0.2f, 0.5f, 1.f}) EXPECT_NEAR(srgb_to_linear(linear_to_srgb(v)), v, 1e-5f);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.2140f, 1e-4f);  // IEC 61966-2-1
}

// encode_png (relief view's frames) gives the bytes write_png writes, for every channel count.
TEST(Image, EncodedPngIsTheWrittenFile) {
  relief::test::TempDir dir;
  for (int channels = 1; channels <= 4; ++channels) {
    Image img(7, 5, channels);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 11) / 9.f - 0.05f;  // also < 0 and > 1
    img.pixels[3] = NAN;
    const std::string path = dir.file("x" + std::to_string(channels) + ".png");
    write_png(path, img);
    std::ifstream f(path, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::vector<unsigned char> bytes = encode_png(img);
    EXPECT_TRUE(file == std::string(bytes.begin(), bytes.end())) << channels << " channels";
    const Image back = decode_image(bytes.data(), bytes.size(), "x.png");
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.channels, channels);
  }
  EXPECT_THROW(encode_png(Image(2, 2, 5)), Error);
}

// encode_png_fast (relief view's frames): other bytes, the same pixels as write_png's file.
TEST(Image, FastPngHasTheWrittenFilesPixels) {
  for (int channels = 1; channels <= 4; ++channels) {
    Image img(13, 6, channels);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float((i * 7) % 23) / 20.f - 0.05f;
    img.pixels[5] = INFINITY;
    const std::vector<unsigned char> slow = encode_png(img), fast = encode_png_fast(img);
    const Image a = decode_image(slow.data(), slow.size(), "slow.png"), b = decode_image(fast.data(), fast.size(), "fast.png");
    EXPECT_EQ(b.width, 13);
    EXPECT_EQ(b.height, 6);
    EXPECT_EQ(b.channels, channels);
    EXPECT_TRUE(a.pixels == b.pixels) << channels << " channels";
  }
  EXPECT_THROW(encode_png_fast(Image(0, 0, 3)), Error);
}
