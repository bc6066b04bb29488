#include "tipflow/sequence_io/sequence_writer.hpp"

#include <cstdio>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "atomic_file.hpp"
#include "validate.hpp"
#include "yaml_emit.hpp"

namespace tipflow::sequence_io {
namespace {

std::string image_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frames/%06zu.png", index);
  return name;
}

std::optional<std::string> image_problem(const cv::Mat& image, const CameraInfo& camera) {
  if (image.empty()) return "image is empty";
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
    return "image must be 8-bit grey (CV_8UC1) or 8-bit BGR (CV_8UC3)";
  if (image.cols != camera.width || image.rows != camera.height)
    return "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
           " but camera says " + std::to_string(camera.width) + "x" +
           std::to_string(camera.height);
  return std::nullopt;
}

void emit_frame(YAML::Emitter& out, const Frame& f) {
  using detail::emit_number;
  out << YAML::BeginMap;
  out << YAML::Key << "image" << YAML::Value << f.image;
  out << YAML::Key << "t" << YAML::Value;
  emit_number(out, f.t);
  out << YAML::Key << "T_cam_hand" << YAML::Value;
  detail::emit_row_major(out, f.T_cam_hand);
  if (!f.joints.empty()) {
    out << YAML::Key << "joints" << YAML::Value;
    detail::emit_numbers(out, f.joints);
  }
  if (f.truth_tip_px) {
    out << YAML::Key << "truth_tip_px" << YAML::Value;
    detail::emit_row_major(out, *f.truth_tip_px);
  }
  if (f.truth_tip_radius_px) {
    out << YAML::Key << "truth_tip_radius_px" << YAML::Value;
    emit_number(out, *f.truth_tip_radius_px);
  }
  out << YAML::EndMap;
}

void emit_truth(YAML::Emitter& out, const Truth& truth) {
  if (!truth.tip_hand && !truth.tip_radius) return;
  out << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
  if (truth.tip_hand) {
    out << YAML::Key << "tip_hand" << YAML::Value;
    detail::emit_row_major(out, truth.tip_hand->transpose());
  }
  if (truth.tip_radius) {
    out << YAML::Key << "tip_radius" << YAML::Value;
    detail::emit_number(out, *truth.tip_radius);
  }
  out << YAML::EndMap;
}

std::string sequence_yaml(const CameraInfo& camera, const std::vector<Frame>& frames,
                          const Truth& truth) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormatString;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << camera.width;
  out << YAML::Key << "height" << YAML::Value << camera.height;
  out << YAML::Key << "K" << YAML::Value;
  detail::emit_row_major(out, camera.K);
  out << YAML::EndMap;
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const Frame& f : frames) emit_frame(out, f);
  out << YAML::EndSeq;
  emit_truth(out, truth);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

SequenceWriter::SequenceWriter(std::filesystem::path dir, CameraInfo camera)
    : dir_(std::move(dir)), camera_(std::move(camera)) {
  const std::filesystem::path yaml_file = dir_ / "sequence.yaml";
  if (auto bad = detail::camera_problem(camera_))
    throw SequenceError({.file = yaml_file, .key = bad->key}, bad->text);
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "frames", ec);
  if (ec)
    throw SequenceError({.file = dir_ / "frames"}, "cannot create directory: " + ec.message());
  std::filesystem::remove(yaml_file, ec);
  if (ec) throw SequenceError({.file = yaml_file}, "cannot remove the old file: " + ec.message());
}

void SequenceWriter::add(const Frame& frame, const cv::Mat& image) {
  const std::size_t index = frames_.size();
  const std::filesystem::path yaml_file = dir_ / "sequence.yaml";
  if (finished_)
    throw SequenceError({.file = yaml_file, .frame = index}, "add() after finish()");
  if (auto bad = detail::frame_problem(frame))
    throw SequenceError({.file = yaml_file, .frame = index, .key = bad->key}, bad->text);
  if (index > 0)
    if (auto bad = detail::time_order_problem(frames_.back().t, frame.t, index - 1))
      throw SequenceError({.file = yaml_file, .frame = index, .key = "t"}, *bad);
  Frame stored = frame;
  stored.image = image_name(index);
  const std::filesystem::path image_file = dir_ / stored.image;
  const ErrorLocation at_image{.file = image_file, .frame = index, .key = "image"};
  if (auto bad = image_problem(image, camera_)) throw SequenceError(at_image, *bad);
  bool written = false;
  try {
    written = cv::imwrite(image_file.string(), image);
  } catch (const cv::Exception& e) {
    throw SequenceError(at_image, std::string("cannot write the image: ") + e.what());
  }
  if (!written) throw SequenceError(at_image, "cannot write the image");
  frames_.push_back(std::move(stored));
}

void SequenceWriter::finish(const Truth& truth) {
  const std::filesystem::path yaml_file = dir_ / "sequence.yaml";
  if (finished_) throw SequenceError({.file = yaml_file}, "finish() called twice");
  if (frames_.empty())
    throw SequenceError({.file = yaml_file, .key = "frames"}, "no frames added, needs at least one");
  if (auto bad = detail::truth_problem(truth))
    throw SequenceError({.file = yaml_file, .key = bad->key}, bad->text);
  detail::write_file_atomically(yaml_file, sequence_yaml(camera_, frames_, truth));
  finished_ = true;
}

}  // namespace tipflow::sequence_io
