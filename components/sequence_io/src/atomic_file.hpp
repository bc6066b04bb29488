#pragma once

#include <filesystem>
#include <string>

namespace tipflow::sequence_io::detail {

// Writes `content` to `<target>.partial`, then renames it over `target`, so
// readers see either no file or the whole file. Throws SequenceError.
void write_file_atomically(const std::filesystem::path& target, const std::string& content);

}  // namespace tipflow::sequence_io::detail
