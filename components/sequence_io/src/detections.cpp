#include "tipflow/sequence_io/detections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include "atomic_file.hpp"
#include "number_text.hpp"

namespace tipflow::sequence_io {
namespace {

constexpr std::array<std::string_view, 5> kColumns{"frame", "u", "v", "scale_px", "score"};

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(detail::trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// The file's lines without their "\n" or "\r\n"; a final newline adds no line.
std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw SequenceError({.file = path}, "no such file");
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw SequenceError({.file = path}, "cannot read the file");
  if (!lines.empty() && lines.front().starts_with("\xEF\xBB\xBF")) lines.front().erase(0, 3);
  return lines;
}

class RowParser {
 public:
  RowParser(const std::filesystem::path& path, std::size_t n_frames)
      : path_(path), n_frames_(n_frames) {}

  std::size_t parse_header(const std::vector<std::string>& lines) const {
    if (lines.empty() || detail::trim(lines.front()).empty())
      fail(1, {}, "missing header line 'frame,u,v,scale_px,score'");
    const auto names = split_fields(lines.front());
    for (std::size_t i = 0; i < kColumns.size(); ++i)
      if (i >= names.size() || names[i] != kColumns[i])
        fail(1, {}, "header must start with 'frame,u,v,scale_px,score', column " +
                        std::to_string(i + 1) + " is '" +
                        (i < names.size() ? std::string(names[i]) : std::string()) + "'");
    for (std::size_t i = kColumns.size(); i < names.size(); ++i)
      if (names[i].empty()) fail(1, {}, "column " + std::to_string(i + 1) + " has no name");
    return names.size();
  }

  DetectionRow parse_row(std::string_view line, int line_number, std::size_t n_columns) const {
    const auto fields = split_fields(line);
    if (fields.size() != n_columns)
      fail(line_number, {}, "has " + std::to_string(fields.size()) + " fields, the header has " +
                                std::to_string(n_columns));
    DetectionRow row;
    row.frame = frame_index(fields[0], line_number);
    row.u = finite(fields[1], line_number, "u");
    row.v = finite(fields[2], line_number, "v");
    if (!fields[3].empty()) {
      row.scale_px = finite(fields[3], line_number, "scale_px");
      if (*row.scale_px < 0.0) fail(line_number, "scale_px", "a radius cannot be negative");
    }
    row.score = finite(fields[4], line_number, "score");
    return row;
  }

  [[noreturn]] void fail(int line, std::string column, const std::string& problem) const {
    throw SequenceError({.file = path_, .csv_column = std::move(column), .line = line}, problem);
  }

 private:
  int frame_index(std::string_view text, int line) const {
    const auto index = detail::parse_int(text);
    if (!index) fail(line, "frame", "not an integer: '" + std::string(text) + "'");
    if (*index < 0) fail(line, "frame", "negative frame index " + std::to_string(*index));
    if (static_cast<std::size_t>(*index) >= n_frames_)
      fail(line, "frame", "frame index " + std::to_string(*index) +
                              " is out of range, the sequence has " + std::to_string(n_frames_) +
                              " frames");
    return *index;
  }

  double finite(std::string_view text, int line, const char* column) const {
    if (text.empty()) fail(line, column, "is empty, must be a number");
    const auto value = detail::parse_double(text);
    if (!value) fail(line, column, "not a number: '" + std::string(text) + "'");
    if (!std::isfinite(*value)) fail(line, column, "not a finite number: '" + std::string(text) + "'");
    return *value;
  }

  const std::filesystem::path& path_;
  std::size_t n_frames_;
};

}  // namespace

std::vector<FrameDetections> read_detections(const std::filesystem::path& path,
                                             std::size_t n_frames) {
  const RowParser parser(path, n_frames);
  const std::vector<std::string> lines = read_lines(path);
  const std::size_t n_columns = parser.parse_header(lines);
  std::vector<FrameDetections> groups;
  std::map<int, int> first_line;  // frame -> line of its first row
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (detail::trim(lines[i]).empty()) continue;
    const int line_number = static_cast<int>(i + 1);
    DetectionRow row = parser.parse_row(lines[i], line_number, n_columns);
    if (!groups.empty() && groups.back().frame == row.frame) {
      groups.back().candidates.push_back(row);
      continue;
    }
    if (const auto seen = first_line.find(row.frame); seen != first_line.end())
      parser.fail(line_number, "frame",
                  "rows of frame " + std::to_string(row.frame) +
                      " are not adjacent (its first row is on line " +
                      std::to_string(seen->second) + ")");
    first_line.emplace(row.frame, line_number);
    groups.push_back({row.frame, {row}});
  }
  std::sort(groups.begin(), groups.end(),
            [](const FrameDetections& a, const FrameDetections& b) { return a.frame < b.frame; });
  return groups;
}

namespace {

void check_for_writing(const std::filesystem::path& path, const FrameDetections& group) {
  const auto fail = [&](const char* column, const std::string& problem) {
    throw SequenceError({.file = path, .frame = static_cast<std::size_t>(std::max(group.frame, 0)),
                         .csv_column = column},
                        problem);
  };
  if (group.frame < 0) fail("frame", "negative frame index " + std::to_string(group.frame));
  if (group.candidates.empty()) fail("frame", "no candidates for this frame");
  for (const DetectionRow& row : group.candidates) {
    if (row.frame != group.frame)
      fail("frame", "a candidate says frame " + std::to_string(row.frame));
    if (!std::isfinite(row.u)) fail("u", "not a finite number");
    if (!std::isfinite(row.v)) fail("v", "not a finite number");
    if (row.scale_px && !(std::isfinite(*row.scale_px) && *row.scale_px >= 0.0))
      fail("scale_px", "must be a finite, non-negative radius");
    if (!std::isfinite(row.score)) fail("score", "not a finite number");
  }
}

}  // namespace

void write_detections(const std::filesystem::path& path,
                      const std::vector<FrameDetections>& detections) {
  std::ostringstream out;
  out << "frame,u,v,scale_px,score\n";
  std::set<int> written;
  for (const FrameDetections& group : detections) {
    check_for_writing(path, group);
    if (!written.insert(group.frame).second)
      throw SequenceError({.file = path, .frame = static_cast<std::size_t>(group.frame),
                           .csv_column = "frame"},
                          "frame listed twice");
    for (const DetectionRow& row : group.candidates)
      out << row.frame << ',' << detail::format_double(row.u) << ','
          << detail::format_double(row.v) << ','
          << (row.scale_px ? detail::format_double(*row.scale_px) : std::string()) << ','
          << detail::format_double(row.score) << '\n';
  }
  detail::write_file_atomically(path, out.str());
}

}  // namespace tipflow::sequence_io
