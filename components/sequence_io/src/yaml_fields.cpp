#include "yaml_fields.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "number_text.hpp"

namespace tipflow::sequence_io::detail {
namespace {

void set_mark(ErrorLocation& where, const YAML::Mark& mark) {
  if (mark.is_null()) return;
  where.line = mark.line + 1;
  where.column = mark.column + 1;
}

std::string quoted(const std::string& text) { return "'" + text + "'"; }

// The key node of map[name]: a null value's own mark points at the next token.
YAML::Node key_node(const YAML::Node& map, const std::string& name) {
  for (const auto& entry : map)
    if (entry.first.IsScalar() && entry.first.Scalar() == name) return entry.first;
  return map;
}

}  // namespace

YAML::Node load_yaml_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw SequenceError({.file = file}, "no such file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  if (!in) throw SequenceError({.file = file}, "cannot read the file");
  try {
    return YAML::Load(content.str());
  } catch (const YAML::Exception& e) {
    ErrorLocation where{.file = file};
    set_mark(where, e.mark);
    throw SequenceError(where, "malformed YAML: " + e.msg);
  }
}

void YamlFields::fail(const YAML::Node& at, const std::string& key,
                      const std::string& problem) const {
  ErrorLocation where{.file = file_, .frame = frame_, .key = key};
  if (at.IsDefined()) set_mark(where, at.Mark());
  throw SequenceError(where, problem);
}

void YamlFields::expect_map(const YAML::Node& node, const std::string& key) const {
  if (!node.IsMap()) fail(node, key, "must be a mapping of keys to values");
}

YAML::Node YamlFields::required(const YAML::Node& map, const std::string& name,
                                const std::string& key) const {
  YAML::Node child = map[name];
  if (!child.IsDefined()) fail(map, key, "required key is missing");
  if (child.IsNull()) fail(key_node(map, name), key, "required key has no value");
  return child;
}

YAML::Node YamlFields::optional(const YAML::Node& map, const std::string& name) const {
  YAML::Node child = map[name];
  if (child.IsDefined() && child.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  return child;
}

std::string YamlFields::scalar(const YAML::Node& node, const std::string& key,
                               const std::string& expected) const {
  if (node.IsNull()) fail(node, key, "has no value, must be " + expected);
  if (!node.IsScalar()) fail(node, key, "must be " + expected);
  return node.Scalar();
}

std::string YamlFields::text(const YAML::Node& node, const std::string& key) const {
  const std::string value = scalar(node, key, "a text");
  if (value.empty()) fail(node, key, "is empty");
  return value;
}

double YamlFields::number(const YAML::Node& node, const std::string& key) const {
  const std::string value = scalar(node, key, "a number");
  const auto parsed = parse_double(value);
  if (!parsed) fail(node, key, "not a number: " + quoted(value));
  if (!std::isfinite(*parsed)) fail(node, key, "not a finite number: " + quoted(value));
  return *parsed;
}

int YamlFields::integer(const YAML::Node& node, const std::string& key) const {
  const std::string value = scalar(node, key, "an integer");
  const auto parsed = parse_int(value);
  if (!parsed) fail(node, key, "not an integer: " + quoted(value));
  return *parsed;
}

std::vector<double> YamlFields::numbers(const YAML::Node& node, const std::string& key,
                                        std::optional<std::size_t> count) const {
  const std::string expected =
      count ? "a list of " + std::to_string(*count) + " numbers" : "a list of numbers";
  if (!node.IsSequence()) fail(node, key, "must be " + expected);
  if (count && node.size() != *count)
    fail(node, key, "has " + std::to_string(node.size()) + " elements, must be " + expected);
  std::vector<double> values;
  values.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node element = node[i];
    const std::string where = key + "[" + std::to_string(i) + "]";
    values.push_back(number(element, where));
  }
  return values;
}

}  // namespace tipflow::sequence_io::detail
