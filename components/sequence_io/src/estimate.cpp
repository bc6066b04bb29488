#include "tipflow/sequence_io/estimate.hpp"

#include <cmath>

#include "atomic_file.hpp"
#include "yaml_emit.hpp"
#include "yaml_fields.hpp"

namespace tipflow::sequence_io {
namespace {

struct EstimateProblem {
  std::string key;
  std::string text;
};

std::optional<EstimateProblem> estimate_problem(const EstimateFile& e) {
  if (!e.tip_hand.allFinite()) return EstimateProblem{"tip_hand", "not all finite"};
  if (e.covariance && !e.covariance->allFinite())
    return EstimateProblem{"covariance", "not all finite"};
  if (e.detections_total < 0) return EstimateProblem{"detections_total", "must not be negative"};
  if (e.detections_used < 0 || e.detections_used > e.detections_total)
    return EstimateProblem{"detections_used", "must be between 0 and detections_total (" +
                                                  std::to_string(e.detections_total) + ")"};
  if (!std::isfinite(e.reprojection_rms_px) || e.reprojection_rms_px < 0.0)
    return EstimateProblem{"reprojection_rms_px", "must be a finite, non-negative number"};
  return std::nullopt;
}

std::string estimate_yaml(const EstimateFile& e) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "tip_hand" << YAML::Value;
  detail::emit_row_major(out, e.tip_hand.transpose());
  if (e.covariance) {
    out << YAML::Key << "covariance" << YAML::Value;
    detail::emit_row_major(out, *e.covariance);
  }
  out << YAML::Key << "detections_used" << YAML::Value << e.detections_used;
  out << YAML::Key << "detections_total" << YAML::Value << e.detections_total;
  out << YAML::Key << "reprojection_rms_px" << YAML::Value;
  detail::emit_number(out, e.reprojection_rms_px);
  if (!e.notes.empty()) {
    out << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
    for (const std::string& note : e.notes) out << YAML::DoubleQuoted << note;
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::vector<std::string> read_notes(const detail::YamlFields& fields, const YAML::Node& node) {
  std::vector<std::string> notes;
  if (!node.IsDefined()) return notes;
  if (!node.IsSequence()) fields.fail(node, "notes", "must be a list of texts");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node note = node[i];
    if (!note.IsScalar()) fields.fail(note, "notes[" + std::to_string(i) + "]", "must be a text");
    notes.push_back(note.Scalar());
  }
  return notes;
}

}  // namespace

void write_estimate(const std::filesystem::path& path, const EstimateFile& estimate) {
  if (auto bad = estimate_problem(estimate))
    throw SequenceError({.file = path, .key = bad->key}, bad->text);
  detail::write_file_atomically(path, estimate_yaml(estimate));
}

EstimateFile read_estimate(const std::filesystem::path& path) {
  const YAML::Node root = detail::load_yaml_file(path);
  const detail::YamlFields fields(path);
  fields.expect_map(root, "(top level)");
  EstimateFile e;
  const auto tip = fields.numbers(fields.required(root, "tip_hand", "tip_hand"), "tip_hand", 3);
  e.tip_hand = Eigen::Vector3d(tip[0], tip[1], tip[2]);
  if (const YAML::Node cov = fields.optional(root, "covariance"); cov.IsDefined()) {
    const auto c = fields.numbers(cov, "covariance", 9);
    e.covariance = Eigen::Matrix3d{{c[0], c[1], c[2]}, {c[3], c[4], c[5]}, {c[6], c[7], c[8]}};
  }
  const YAML::Node used = fields.required(root, "detections_used", "detections_used");
  const YAML::Node total = fields.required(root, "detections_total", "detections_total");
  const YAML::Node rms = fields.required(root, "reprojection_rms_px", "reprojection_rms_px");
  e.detections_used = fields.integer(used, "detections_used");
  e.detections_total = fields.integer(total, "detections_total");
  e.reprojection_rms_px = fields.number(rms, "reprojection_rms_px");
  e.notes = read_notes(fields, fields.optional(root, "notes"));
  if (auto bad = estimate_problem(e)) {
    const YAML::Node at = bad->key == "detections_total" ? total
                          : bad->key == "detections_used" ? used
                                                          : rms;
    fields.fail(at, bad->key, bad->text);
  }
  return e;
}

}  // namespace tipflow::sequence_io
