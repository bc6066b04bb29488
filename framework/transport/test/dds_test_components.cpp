// Components for the DDS transport's tests: an image source whose every
// field and byte is a known function of the image's index, and a checker
// that recomputes them, so that an image damaged, cut short or shifted on
// the way between processes (in either wire form) is caught.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "tipflow/framework/component.hpp"

namespace tipflow::transport::test {
namespace {

struct Shape {
  std::uint32_t width, height, channels;
};

// Image k: a 640x480 BGR camera frame when k is even, a small 320x240 grey
// one when odd, except image 5, which fills msg::Image's whole capacity
// (1280x960 BGR): sizes change from image to image, as does the used part.
Shape shape_of(std::uint64_t k) {
  if (k == 5) return {1280, 960, 3};
  return k % 2 ? Shape{320, 240, 1} : Shape{640, 480, 3};
}

// Byte i of image k: varies along the row, between rows and between images.
std::uint8_t byte_of(std::uint64_t k, std::uint32_t i) {
  return static_cast<std::uint8_t>(i * 7u + (i >> 8) * 13u + (i >> 16) * 29u + k * 101u);
}

std::string frame_id_of(std::uint64_t k) { return "frame" + std::to_string(k); }
double k_entry(std::uint64_t k, int j) { return static_cast<double>(k) + 0.125 * j; }

class PatternImageSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes `count` images whose header and pixels are functions of their index (DDS tests).");
    s.output<msg::Image>("image", "frames of several sizes and encodings");
    s.param("rate_hz", 100.0, "tick rate").range(0.001, 1e6);
    s.param("count", 8, "how many").at_least(0);
    s.param("loan", false, "fill each image in a buffer from ctx.loan() (the transport's, where it lends one)");
    s.param("pid_file", "", "write this process's id there (for a checker that waits for it to end)");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    count_ = p.get<int>("count");
    loan_ = p.get<bool>("loan");
    if (const auto f = p.get<std::string>("pid_file"); !f.empty()) std::ofstream(f) << getpid() << '\n';
  }
  void process(Context& ctx) override {
    if (k_ >= static_cast<std::uint64_t>(count_)) return ctx.end_of_stream();
    if (loan_) {
      Loaned<msg::Image> m = ctx.loan<msg::Image>("image");
      fill(*m, ctx.now_ns());
      zero_copy_ += m.zero_copy();
      ctx.publish<msg::Image>("image", std::move(m));
    } else {
      auto m = std::make_shared<msg::Image>();
      fill(*m, ctx.now_ns());
      ctx.publish<msg::Image>("image", std::move(m));
    }
    if (++k_ >= static_cast<std::uint64_t>(count_)) {
      if (loan_) ctx.info(std::to_string(zero_copy_) + " of " + std::to_string(k_) + " images published from the transport's loans");
      ctx.end_of_stream();
    }
  }

 private:
  // Image k_, every field; `m` may be a reused buffer that holds an earlier image.
  void fill(msg::Image& m, std::int64_t stamp_ns) const {
    const Shape s = shape_of(k_);
    m.stamp(make_time(stamp_ns));
    m.seq(k_);
    const std::string id = frame_id_of(k_);
    std::strncpy(m.frame_id().data(), id.c_str(), m.frame_id().size() - 1);
    m.width(s.width);
    m.height(s.height);
    m.encoding(s.channels == 1 ? msg::ENCODING_MONO8 : msg::ENCODING_BGR8);
    m.step(s.width * s.channels);
    for (int j = 0; j < 9; ++j) m.K()[j] = k_entry(k_, j);
    m.data_size(s.width * s.height * s.channels);
    for (std::uint32_t i = 0; i < m.data_size(); ++i) m.data()[i] = byte_of(k_, i);
  }

  int count_ = 0;
  bool loan_ = false;
  int zero_copy_ = 0;
  std::uint64_t k_ = 0;
};

// "" when image m is what the source made for its seq, else what differs.
std::string check(const msg::Image& m) {
  const std::uint64_t k = m.seq();
  const Shape s = shape_of(k);
  if (m.width() != s.width || m.height() != s.height) return "size";
  if (m.encoding() != (s.channels == 1 ? msg::ENCODING_MONO8 : msg::ENCODING_BGR8)) return "encoding";
  if (m.step() != s.width * s.channels) return "step";
  if (m.data_size() != s.width * s.height * s.channels) return "data_size " + std::to_string(m.data_size());
  if (std::string(m.frame_id().data(), strnlen(m.frame_id().data(), m.frame_id().size())) != frame_id_of(k))
    return "frame_id";
  for (int j = 0; j < 9; ++j)
    if (m.K()[j] != k_entry(k, j)) return "K[" + std::to_string(j) + "]";
  for (std::uint32_t i = 0; i < m.data_size(); ++i)
    if (m.data()[i] != byte_of(k, i)) return "byte " + std::to_string(i);
  return "";
}

class PatternImageCheck : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Checks every field and byte of each image from pattern_image_source; one line per image (DDS tests).");
    s.input<msg::Image>("image", "frames");
    s.param("path", "", "output file: 'seq width height ok', or 'seq BAD what'");
    s.param("keep", 0, "also keep the last `keep` images and check each again when it leaves that window and at the "
                       "end: 'late seq ok', or 'late seq changed' (the writer reused the buffer it was read in)")
        .at_least(0);
    s.param("writer_pid_file", "",
            "before the checks at the end, wait (up to 30 s) for the process whose id the source wrote there to end: "
            "'writer gone', or 'writer still running'");
  }
  void configure(const Params& p, Context&) override {
    out_.open(p.get<std::string>("path"));
    if (!out_) throw std::runtime_error("cannot write '" + p.get<std::string>("path") + "'");
    keep_ = static_cast<std::size_t>(p.get<int>("keep"));
    writer_pid_file_ = p.get<std::string>("writer_pid_file");
  }
  void process(Context& ctx) override {
    const auto m = ctx.input<msg::Image>("image");
    const std::string why = check(*m);
    out_ << m->seq() << ' ';
    if (why.empty()) out_ << m->width() << ' ' << m->height() << " ok\n";
    else out_ << "BAD " << why << '\n';
    if (keep_ > 0) {
      kept_.emplace_back(m->seq(), m);
      if (kept_.size() > keep_) late_check();
    }
    out_.flush();
  }
  // After the run: the writer's process has finished; with
  // writer_pid_file, it is gone too (and with it Fast DDS's own mapping of
  // its pool in this process) before the kept images are checked again.
  void stop(Context&) override {
    if (!writer_pid_file_.empty()) out_ << (writer_gone() ? "writer gone\n" : "writer still running\n");
    while (!kept_.empty()) late_check();
    out_.flush();
  }

 private:
  void late_check() {
    const auto& [seq, m] = kept_.front();
    out_ << "late " << seq << (m->seq() == seq && check(*m).empty() ? " ok\n" : " changed\n");
    kept_.pop_front();
  }
  // Waits for the writer's process to end: no such process, or a zombie
  // (its memory, and its DDS participant, gone) that its supervisor has not
  // reaped yet. Waiting on the process itself, with a bound.
  bool writer_gone() const {
    int pid = 0;
    std::ifstream(writer_pid_file_) >> pid;
    if (pid <= 0) return false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < until) {
      if (kill(pid, 0) != 0 && errno == ESRCH) return true;
      std::ifstream status("/proc/" + std::to_string(pid) + "/status");
      for (std::string line; std::getline(status, line);)
        if (line.rfind("State:", 0) == 0 && line.find('Z') != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  std::ofstream out_;
  std::size_t keep_ = 0;
  std::string writer_pid_file_;
  std::deque<std::pair<std::uint64_t, std::shared_ptr<const msg::Image>>> kept_;
};

}  // namespace
}  // namespace tipflow::transport::test

TIPFLOW_COMPONENT(tipflow::transport::test::PatternImageSource, "pattern_image_source")
TIPFLOW_COMPONENT(tipflow::transport::test::PatternImageCheck, "pattern_image_check")
