// relief.read_image: the stored values of an image file or of encoded bytes (a PNG from relief
// view's HTTP API, say) as a numpy array, decoded by relief's own readers. Tests and benchmarks
// compare exact 8- and 16-bit codes, so this gives codes, not floats: no second PNG reader in Python.
#include <cstring>

#include "bindings.h"
#include "relief/image/image.h"

namespace relief_python {

namespace {

template <class T>
py::array_t<T> codes_array(const relief::RawImage& raw) {
  py::array_t<T> out({py::ssize_t(raw.height), py::ssize_t(raw.width), py::ssize_t(raw.channels)});
  std::memcpy(out.mutable_data(), raw.data.data(), raw.data.size());
  return out;
}

py::array read_image(py::object source) {
  relief::RawImage raw;
  if (py::isinstance<py::bytes>(source)) {
    const std::string bytes = source.cast<std::string>();
    py::gil_scoped_release unlocked;
    raw = relief::decode_image_raw(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), "<bytes>");
  } else {
    const std::string file = path_string(source, "source");
    py::gil_scoped_release unlocked;
    raw = relief::read_image_raw(file);
  }
  switch (raw.format) {
    case relief::PixelFormat::U8: return codes_array<uint8_t>(raw);
    case relief::PixelFormat::U16: return codes_array<uint16_t>(raw);
    case relief::PixelFormat::F32: return codes_array<float>(raw);
    default: {  // block-compressed (DDS): the decoded values
      relief::Image img = relief::to_float_image(raw);
      return to_numpy(std::move(img.pixels), {img.height, img.width, img.channels});
    }
  }
}

}  // namespace

void bind_image(py::module_& m) {
  m.def("read_image", &read_image, py::arg("source"),
        R"(read_image(source) -> numpy.ndarray

An image file (str or os.PathLike) or encoded bytes (PNG, JPEG, EXR, WebP, DDS, ...) as an
H x W x C array of its stored values: uint8 or uint16 codes for 8- and 16-bit files (no sRGB
decoding), float32 for EXR/HDR and for decoded BC blocks. Raises relief.Error("FILE: problem").)");
}

}  // namespace relief_python
