#include "atomic_file.hpp"

#include <fstream>
#include <system_error>

#include "tipflow/sequence_io/error.hpp"

namespace tipflow::sequence_io::detail {

void write_file_atomically(const std::filesystem::path& target, const std::string& content) {
  std::filesystem::path partial = target;
  partial += ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw SequenceError({.file = target}, "cannot write the file (via " + partial.string() + ")");
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, target, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw SequenceError({.file = target}, "cannot rename " + partial.string() + ": " + ec.message());
  }
}

}  // namespace tipflow::sequence_io::detail
