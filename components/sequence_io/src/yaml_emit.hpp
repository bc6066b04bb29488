#pragma once

#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "number_text.hpp"

namespace tipflow::sequence_io::detail {

// A number as its shortest round-trip text, so a write-read cycle is bit-exact.
inline YAML::Emitter& emit_number(YAML::Emitter& out, double value) {
  return out << format_double(value);
}

// A flow list "[a, b, ...]" of a matrix's elements in row-major order.
template <typename Derived>
YAML::Emitter& emit_row_major(YAML::Emitter& out, const Eigen::MatrixBase<Derived>& m) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) emit_number(out, m(r, c));
  return out << YAML::EndSeq;
}

inline YAML::Emitter& emit_numbers(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) emit_number(out, v);
  return out << YAML::EndSeq;
}

}  // namespace tipflow::sequence_io::detail
