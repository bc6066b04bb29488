#pragma once

#include <filesystem>
#include <string>

namespace tipflow::sequence_io::detail {

// What the IHDR chunk of a PNG says, read without decoding the image.
struct PngHeader {
  int width = 0;
  int height = 0;
  int bit_depth = 0;
  int colour_type = 0;  // 0 grey, 2 RGB, 3 palette, 4 grey+alpha, 6 RGBA
};

struct PngCheck {
  PngHeader header;
  std::string problem;  // empty when the file is a usable PNG
};

// Reads the signature and IHDR (bytes 0-32) and checks that the file ends with
// an IEND chunk, which catches truncated files cheaply. Hand-written because
// OpenCV offers no header-only query. A usable PNG is 8-bit grey or 8-bit RGB.
PngCheck check_png(const std::filesystem::path& file);

}  // namespace tipflow::sequence_io::detail
