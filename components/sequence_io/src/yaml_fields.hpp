#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tipflow/sequence_io/error.hpp"

namespace tipflow::sequence_io::detail {

// Parses a whole YAML file; a missing file or a yaml-cpp parser error
// becomes a SequenceError with the line and column of the problem.
YAML::Node load_yaml_file(const std::filesystem::path& file);

// Typed access to the keys of one YAML file, turning every problem into a
// SequenceError that names the file, the frame (if any), the key and the
// line:column of the offending node.
class YamlFields {
 public:
  explicit YamlFields(std::filesystem::path file, std::optional<std::size_t> frame = {})
      : file_(std::move(file)), frame_(frame) {}

  YamlFields for_frame(std::size_t index) const { return YamlFields(file_, index); }
  const std::filesystem::path& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& problem) const;

  // `node` (known to the user as `key`) must be a mapping.
  void expect_map(const YAML::Node& node, const std::string& key) const;
  // map[name], which must be present and not null; `key` is how the
  // message names it.
  YAML::Node required(const YAML::Node& map, const std::string& name,
                      const std::string& key) const;
  // map[name], or an undefined node when it is absent or null ("~", "null",
  // nothing), which an optional key may be.
  YAML::Node optional(const YAML::Node& map, const std::string& name) const;

  std::string text(const YAML::Node& node, const std::string& key) const;
  double number(const YAML::Node& node, const std::string& key) const;
  int integer(const YAML::Node& node, const std::string& key) const;
  // A list of finite numbers, of exactly `count` elements when given.
  std::vector<double> numbers(const YAML::Node& node, const std::string& key,
                              std::optional<std::size_t> count = {}) const;

 private:
  std::string scalar(const YAML::Node& node, const std::string& key,
                     const std::string& expected) const;

  std::filesystem::path file_;
  std::optional<std::size_t> frame_;
};

}  // namespace tipflow::sequence_io::detail
