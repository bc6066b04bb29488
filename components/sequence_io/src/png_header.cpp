#include "png_header.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <system_error>

namespace tipflow::sequence_io::detail {
namespace {

constexpr std::array<unsigned char, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
// An IEND chunk is always: length 0, "IEND", CRC AE 42 60 82.
constexpr std::array<unsigned char, 12> kIend{0, 0, 0, 0, 'I', 'E', 'N', 'D',
                                              0xAE, 0x42, 0x60, 0x82};
constexpr std::size_t kHeaderBytes = 33;  // signature, IHDR length/type/data/CRC

std::uint32_t big_endian(const unsigned char* bytes) {
  return (std::uint32_t{bytes[0]} << 24) | (std::uint32_t{bytes[1]} << 16) |
         (std::uint32_t{bytes[2]} << 8) | std::uint32_t{bytes[3]};
}

std::string colour_name(int colour_type) {
  switch (colour_type) {
    case 0: return "grey";
    case 2: return "RGB";
    case 3: return "palette";
    case 4: return "grey+alpha";
    case 6: return "RGBA";
    default: return "unknown colour type " + std::to_string(colour_type);
  }
}

std::string format_problem(const PngHeader& h) {
  if (h.width <= 0 || h.height <= 0) return "PNG header gives a non-positive size";
  if (h.bit_depth == 8 && (h.colour_type == 0 || h.colour_type == 2)) return {};
  return "PNG is " + std::to_string(h.bit_depth) + "-bit " + colour_name(h.colour_type) +
         "; the format allows only 8-bit grey or 8-bit 3-channel colour";
}

}  // namespace

PngCheck check_png(const std::filesystem::path& file) {
  PngCheck check;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    check.problem = "image file is missing";
    return check;
  }
  const auto size = std::filesystem::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  std::array<unsigned char, kHeaderBytes> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  if (ec || !in.is_open()) {
    check.problem = "cannot read the image file";
  } else if (got < kSignature.size() || std::memcmp(head.data(), kSignature.data(), 8) != 0) {
    check.problem = "not a PNG file (bad signature)";
  } else if (got < kHeaderBytes || size < kHeaderBytes + kIend.size()) {
    check.problem = "truncated PNG (" + std::to_string(size) + " bytes)";
  } else if (big_endian(&head[8]) != 13 || std::memcmp(&head[12], "IHDR", 4) != 0) {
    check.problem = "not a PNG file (first chunk is not IHDR)";
  } else {
    std::array<unsigned char, kIend.size()> tail{};
    in.seekg(static_cast<std::streamoff>(size - tail.size()));
    in.read(reinterpret_cast<char*>(tail.data()), tail.size());
    if (!in || tail != kIend) check.problem = "truncated PNG (does not end with an IEND chunk)";
  }
  if (!check.problem.empty()) return check;
  check.header.width = static_cast<int>(big_endian(&head[16]));
  check.header.height = static_cast<int>(big_endian(&head[20]));
  check.header.bit_depth = head[24];
  check.header.colour_type = head[25];
  check.problem = format_problem(check.header);
  return check;
}

}  // namespace tipflow::sequence_io::detail
