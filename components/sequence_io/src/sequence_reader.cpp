#include <string>

#include "png_header.hpp"
#include "tipflow/sequence_io/sequence.hpp"
#include "validate.hpp"
#include "yaml_fields.hpp"

namespace tipflow::sequence_io {
namespace {

using detail::YamlFields;

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> row_major_matrix(const std::vector<double>& values) {
  Eigen::Matrix<double, Rows, Cols> m;
  for (int r = 0; r < Rows; ++r)
    for (int c = 0; c < Cols; ++c) m(r, c) = values[static_cast<std::size_t>(r * Cols + c)];
  return m;
}

void check_format(const YamlFields& fields, const YAML::Node& root) {
  const YAML::Node node = fields.required(root, "format", "format");
  const std::string format = fields.text(node, "format");
  if (format != kFormatString)
    fields.fail(node, "format",
                "is '" + format + "', must be exactly '" + std::string(kFormatString) + "'");
}

CameraInfo read_camera(const YamlFields& fields, const YAML::Node& root) {
  const YAML::Node node = fields.required(root, "camera", "camera");
  fields.expect_map(node, "camera");
  CameraInfo camera;
  const YAML::Node width = fields.required(node, "width", "camera.width");
  const YAML::Node height = fields.required(node, "height", "camera.height");
  const YAML::Node K = fields.required(node, "K", "camera.K");
  camera.width = fields.integer(width, "camera.width");
  camera.height = fields.integer(height, "camera.height");
  camera.K = row_major_matrix<3, 3>(fields.numbers(K, "camera.K", 9));
  if (auto bad = detail::camera_problem(camera)) {
    const YAML::Node at = bad->key == "camera.width" ? width : bad->key == "camera.height" ? height : K;
    fields.fail(at, bad->key, bad->text);
  }
  return camera;
}

void read_frame_truth(const YamlFields& fields, const YAML::Node& node, Frame& frame) {
  if (const YAML::Node px = fields.optional(node, "truth_tip_px"); px.IsDefined())
    frame.truth_tip_px = row_major_matrix<2, 1>(fields.numbers(px, "truth_tip_px", 2));
  if (const YAML::Node r = fields.optional(node, "truth_tip_radius_px"); r.IsDefined()) {
    frame.truth_tip_radius_px = fields.number(r, "truth_tip_radius_px");
    if (auto bad = detail::radius_problem(*frame.truth_tip_radius_px))
      fields.fail(r, "truth_tip_radius_px", *bad);
  }
}

// T_cam_hand is the paper's T_c (eq 1) for this frame's configuration c_i,
// without the pinhole projection, which camera.K supplies.
Frame read_frame(const YamlFields& fields, const YAML::Node& node, bool load_truth) {
  fields.expect_map(node, "frames");
  Frame frame;
  frame.image = fields.text(fields.required(node, "image", "image"), "image");
  frame.t = fields.number(fields.required(node, "t", "t"), "t");
  const YAML::Node T = fields.required(node, "T_cam_hand", "T_cam_hand");
  frame.T_cam_hand = row_major_matrix<4, 4>(fields.numbers(T, "T_cam_hand", 16));
  if (auto bad = detail::rigid_transform_problem(frame.T_cam_hand))
    fields.fail(T, "T_cam_hand", *bad);
  if (const YAML::Node joints = fields.optional(node, "joints"); joints.IsDefined())
    frame.joints = fields.numbers(joints, "joints");
  if (load_truth) read_frame_truth(fields, node, frame);
  return frame;
}

std::vector<Frame> read_frames(const YamlFields& fields, const YAML::Node& root,
                               bool load_truth) {
  const YAML::Node node = fields.required(root, "frames", "frames");
  if (!node.IsSequence()) fields.fail(node, "frames", "must be a list of frames");
  if (node.size() == 0) fields.fail(node, "frames", "is empty, needs at least one frame");
  std::vector<Frame> frames;
  frames.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node entry = node[i];
    const YamlFields frame_fields = fields.for_frame(i);
    frames.push_back(read_frame(frame_fields, entry, load_truth));
    if (i == 0) continue;
    if (auto bad = detail::time_order_problem(frames[i - 1].t, frames[i].t, i - 1))
      frame_fields.fail(entry["t"], "t", *bad);
  }
  return frames;
}

Truth read_truth(const YamlFields& fields, const YAML::Node& root) {
  Truth truth;
  const YAML::Node node = fields.optional(root, "truth");
  if (!node.IsDefined()) return truth;
  fields.expect_map(node, "truth");
  if (const YAML::Node tip = fields.optional(node, "tip_hand"); tip.IsDefined())
    truth.tip_hand = row_major_matrix<3, 1>(fields.numbers(tip, "truth.tip_hand", 3));
  if (const YAML::Node r = fields.optional(node, "tip_radius"); r.IsDefined()) {
    truth.tip_radius = fields.number(r, "truth.tip_radius");
    if (auto bad = detail::radius_problem(*truth.tip_radius))
      fields.fail(r, "truth.tip_radius", *bad);
  }
  return truth;
}

void check_image(const Sequence& sequence, std::size_t i, const YAML::Node& image_node,
                 const std::filesystem::path& yaml_file) {
  const std::filesystem::path path = sequence.image_path(i);
  const detail::PngCheck check = detail::check_png(path);
  std::string problem = check.problem;
  const CameraInfo& camera = sequence.camera;
  if (problem.empty() && (check.header.width != camera.width || check.header.height != camera.height))
    problem = "image is " + std::to_string(check.header.width) + "x" +
              std::to_string(check.header.height) + " but camera says " +
              std::to_string(camera.width) + "x" + std::to_string(camera.height);
  if (problem.empty()) return;
  ErrorLocation where{.file = path, .frame = i, .key = "image", .yaml_file = yaml_file};
  if (const YAML::Mark mark = image_node.Mark(); !mark.is_null()) {
    where.line = mark.line + 1;
    where.column = mark.column + 1;
  }
  throw SequenceError(where, problem);
}

}  // namespace

Sequence read_sequence(const std::filesystem::path& dir, const ReadOptions& options) {
  const std::filesystem::path yaml_file = dir / "sequence.yaml";
  const YAML::Node root = detail::load_yaml_file(yaml_file);
  const YamlFields fields(yaml_file);
  if (root.IsNull()) fields.fail(root, "format", "required key is missing (the file is empty)");
  fields.expect_map(root, "(top level)");
  check_format(fields, root);
  Sequence sequence;
  sequence.dir = dir;
  sequence.camera = read_camera(fields, root);
  sequence.frames = read_frames(fields, root, options.load_truth);
  if (options.load_truth) sequence.truth = read_truth(fields, root);
  if (options.check_images)
    for (std::size_t i = 0; i < sequence.frames.size(); ++i)
      check_image(sequence, i, root["frames"][i]["image"], yaml_file);
  return sequence;
}

}  // namespace tipflow::sequence_io
