// Times read_sequence on a 200-frame 640x480 sequence, with and without the
// PNG header checks, and decoding of every image for comparison.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>

#include "tipflow/sequence_io/sequence_io.hpp"

namespace sio = tipflow::sequence_io;
using Clock = std::chrono::steady_clock;

namespace {

double milliseconds_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void write_sequence(const std::filesystem::path& dir, int n_frames) {
  sio::CameraInfo camera{.width = 640, .height = 480};
  camera.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  sio::SequenceWriter writer(dir, camera);
  cv::Mat image(480, 640, CV_8UC3);
  for (int i = 0; i < n_frames; ++i) {
    cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(256));
    sio::Frame frame;
    frame.t = 0.033 * i;
    frame.T_cam_hand(2, 3) = 0.5 + 0.001 * i;
    frame.joints = {0.1 * i, -0.2, 0.3, 0.4, 0.5, 0.6};
    writer.add(frame, image);
  }
  writer.finish();
}

}  // namespace

int main() {
  const int n_frames = 200;
  const int repeats = 20;
  const auto dir = std::filesystem::temp_directory_path() / "tipflow_sequence_io_bench";
  std::filesystem::remove_all(dir);
  write_sequence(dir, n_frames);
  for (bool check_images : {true, false}) {
    const auto start = Clock::now();
    for (int r = 0; r < repeats; ++r) sio::read_sequence(dir, {.check_images = check_images});
    std::printf("read_sequence, %d frames, check_images=%d: %.2f ms per read\n", n_frames,
                check_images, milliseconds_since(start) / repeats);
  }
  const sio::Sequence seq = sio::read_sequence(dir);
  const auto start = Clock::now();
  for (std::size_t i = 0; i < seq.frames.size(); ++i) seq.load_image(i);
  std::printf("load_image (decode) all %d 640x480 BGR frames: %.1f ms\n", n_frames,
              milliseconds_since(start));
  std::filesystem::remove_all(dir);
  return 0;
}
