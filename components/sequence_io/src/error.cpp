#include "tipflow/sequence_io/error.hpp"

#include <sstream>

namespace tipflow::sequence_io {
namespace {

void append_line_column(std::ostringstream& out, const ErrorLocation& where) {
  if (!where.line) return;
  out << ':' << *where.line;
  if (where.column) out << ':' << *where.column;
}

std::string compose(const ErrorLocation& where, const std::string& problem) {
  std::ostringstream out;
  out << where.file.string();
  if (where.yaml_file.empty()) append_line_column(out, where);
  out << ": ";
  if (where.frame) out << "frame " << *where.frame << ": ";
  if (!where.key.empty()) out << "key '" << where.key << "': ";
  if (!where.csv_column.empty()) out << "column '" << where.csv_column << "': ";
  out << problem;
  if (!where.yaml_file.empty()) {
    out << " (named in " << where.yaml_file.string();
    append_line_column(out, where);
    out << ')';
  }
  return out.str();
}

}  // namespace

SequenceError::SequenceError(ErrorLocation where, std::string problem)
    : std::runtime_error(compose(where, problem)),
      where_(std::move(where)),
      problem_(std::move(problem)) {}

}  // namespace tipflow::sequence_io
