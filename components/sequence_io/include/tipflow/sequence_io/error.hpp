#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace tipflow::sequence_io {

// Where a problem was found. Every field that is known is named in the
// message, so a user can go straight to the offending file, line and key.
struct ErrorLocation {
  std::filesystem::path file{};      // sequence.yaml, an image, a CSV or estimate file
  std::optional<std::size_t> frame{};  // index into `frames`, when the problem is per frame
  std::string key{};                 // YAML key, e.g. "camera.K" or "T_cam_hand"
  std::string csv_column{};          // CSV column, e.g. "u"
  std::optional<int> line{};         // 1-based; YAML mark or CSV line
  std::optional<int> column{};       // 1-based; YAML mark only
  // For image errors: the sequence.yaml naming the image; line and column
  // then refer to this file.
  std::filesystem::path yaml_file{};
};

// The one exception type of the package: bad input, unreadable or unwritable
// files. what() reads "<file>:<line>:<column>: frame <i>: key '<key>': <problem>",
// leaving out the parts that are unknown.
class SequenceError : public std::runtime_error {
 public:
  SequenceError(ErrorLocation where, std::string problem);

  const ErrorLocation& where() const noexcept { return where_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  ErrorLocation where_;
  std::string problem_;
};

}  // namespace tipflow::sequence_io
