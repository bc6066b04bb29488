// Small components that exercise the executor in tests and benchmarks.
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/image.hpp"

namespace tipflow::test {

using msg::TipDetection;

// Stamps each message with the graph clock and its own address, so that a
// receiver can prove it got the very object that was published.
std::shared_ptr<TipDetection> numbered(std::uint64_t i, std::int64_t now) {
  auto m = std::make_shared<TipDetection>();
  m->stamp(make_time(now));
  msg::TipCandidate c;
  c.score(static_cast<double>(i));
  c.u(reinterpret_cast<std::uintptr_t>(m.get()));
  m->candidates().push_back(c);
  m->seq(i);
  return m;
}

class CounterSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes `count` numbered detections, one per tick, then ends.");
    s.output<TipDetection>("out", "numbered messages");
    s.param("rate_hz", 100.0, "tick rate").range(0.001, 1e7);
    s.param("count", 10, "how many messages").at_least(0);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override { count_ = p.get<std::uint64_t>("count"); }
  void process(Context& ctx) override {
    if (i_ >= count_) return ctx.end_of_stream();
    ctx.publish<TipDetection>("out", numbered(i_++, ctx.now_ns()));
    if (i_ >= count_) ctx.end_of_stream();
  }

 private:
  std::uint64_t count_ = 0, i_ = 0;
};

class Relay : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Forwards each message unchanged (the same shared object).");
    s.input<TipDetection>("in", "anything");
    s.output<TipDetection>("out", "the same message");
    s.param("say_first", false, "write the seq of the first message it forwards to stderr");
  }
  void configure(const Params& p, Context&) override { say_first_ = p.get<bool>("say_first"); }
  void process(Context& ctx) override {
    auto m = ctx.input<TipDetection>("in");
    if (say_first_) std::cerr << "relay: first message seq " + std::to_string(m->seq()) + "\n" << std::flush;
    say_first_ = false;
    ctx.publish("out", std::move(m));
  }

 private:
  bool say_first_ = false;
};

// out.score = in.score + the latest feedback's score: one half of a cycle.
class Accumulator : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Adds the latest feedback to each input; the feedback closes a loop.");
    s.input<TipDetection>("in", "trigger");
    s.input<TipDetection>("feedback", "latest value, read when `in` arrives").optional().latched();
    s.output<TipDetection>("out", "sum");
  }
  void process(Context& ctx) override {
    auto in = ctx.input<TipDetection>("in");
    auto fb = ctx.input<TipDetection>("feedback");
    auto m = std::make_shared<TipDetection>(*in);
    m->candidates()[0].score(in->candidates()[0].score() + (fb ? fb->candidates()[0].score() : 0.0));
    ctx.publish<TipDetection>("out", std::move(m));
  }
};

class Recorder : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes one line per message to a file: stamp seq score same-object.");
    s.input<TipDetection>("in", "anything");
    s.param("path", "", "output file");
    s.param("stop_after", 0, "ask the graph to stop after this many messages (0: never)").at_least(0);
    s.param("thread", false, "also write which thread ran it (a hash of its id), and flush each line");
  }
  void configure(const Params& p, Context&) override {
    out_.open(p.get<std::string>("path"));
    if (!out_) throw std::runtime_error("cannot write '" + p.get<std::string>("path") + "'");
    stop_after_ = p.get<int>("stop_after");
    thread_ = p.get<bool>("thread");
  }
  void process(Context& ctx) override {
    auto m = ctx.input<TipDetection>("in");
    const auto& c = m->candidates().at(0);
    const bool same = static_cast<std::uintptr_t>(c.u()) == reinterpret_cast<std::uintptr_t>(m.get());
    out_ << m->stamp().nanosec() << ' ' << m->seq() << ' ' << c.score() << ' ' << same;
    if (thread_) out_ << ' ' << std::hash<std::thread::id>{}(std::this_thread::get_id()) << std::endl;
    else out_ << '\n';
    if (stop_after_ && ++n_ >= stop_after_) ctx.request_stop("recorded enough", 0);
  }

 private:
  std::ofstream out_;
  int stop_after_ = 0, n_ = 0;
  bool thread_ = false;
};

class Thrower : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Forwards messages but throws on the one numbered `fail_at`.");
    s.input<TipDetection>("in", "anything");
    s.output<TipDetection>("out", "forwarded");
    s.param("fail_at", 3, "message number that makes it throw");
  }
  void configure(const Params& p, Context&) override { fail_at_ = p.get<std::uint64_t>("fail_at"); }
  void process(Context& ctx) override {
    auto m = ctx.input<TipDetection>("in");
    if (m->seq() == fail_at_) throw std::runtime_error("deliberate failure at message " + std::to_string(fail_at_));
    ctx.publish("out", m);
  }

 private:
  std::uint64_t fail_at_ = 0;
};

// Publishes n copies of each input, numbered by score 0..n-1, in one go.
class Burst : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes n numbered copies of each input at once.");
    s.input<TipDetection>("in", "anything");
    s.output<TipDetection>("out", "copies, score = copy number");
    s.param("n", 3, "copies per input").at_least(1);
  }
  void configure(const Params& p, Context&) override { n_ = p.get<int>("n"); }
  void process(Context& ctx) override {
    auto in = ctx.input<TipDetection>("in");
    for (int k = 0; k < n_; ++k) {
      auto m = numbered(in->seq(), in->stamp().nanosec());
      m->candidates()[0].score(k);
      ctx.publish<TipDetection>("out", std::move(m));
    }
  }

 private:
  int n_ = 1;
};

class PairRecorder : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Receives two streams paired by stamp; writes 'stamp_a stamp_b'.");
    s.input<TipDetection>("a", "first stream").sync("frame");
    s.input<msg::HandPose>("b", "second stream").sync("frame");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_.open(p.get<std::string>("path")); }
  void process(Context& ctx) override {
    out_ << ctx.input<TipDetection>("a")->stamp().nanosec() << ' ' << ctx.input<msg::HandPose>("b")->stamp().nanosec()
         << '\n';
  }

 private:
  std::ofstream out_;
};

class PoseSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes hand poses stamped with the graph clock, skipping every `skip`-th tick.");
    s.output<msg::HandPose>("out", "poses");
    s.param("rate_hz", 100.0, "tick rate").range(0.001, 1e7);
    s.param("count", 10, "how many ticks").at_least(0);
    s.param("skip", 0, "drop every n-th tick (0: none)").at_least(0);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    count_ = p.get<int>("count");
    skip_ = p.get<int>("skip");
  }
  void process(Context& ctx) override {
    const int i = i_++;
    if (i_ >= count_) ctx.end_of_stream();
    if (skip_ && i % skip_ == skip_ - 1) return;
    msg::HandPose p;
    p.stamp(make_time(ctx.now_ns()));
    ctx.publish("out", std::move(p));
  }

 private:
  int count_ = 0, skip_ = 0, i_ = 0;
};

// Publishes camera-sized images stamped with their own address.
class ImageSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes `count` 640x480 BGR images.");
    s.output<msg::Image>("image", "frames");
    s.param("rate_hz", 100.0, "tick rate").range(0.001, 1e7);
    s.param("count", 5, "how many").at_least(0);
    s.param("loan", false, "fill each image in a buffer from ctx.loan()");
    s.param("keep_every", 1, "with loan: publish every n-th loaned image, give the others back").at_least(1);
    s.param("twice", false, "with loan: publish each loan a second time (an error)");
    s.param("publish_on", "image", "with loan: the output to publish it on (another name: an error)");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    count_ = p.get<int>("count");
    loan_ = p.get<bool>("loan");
    keep_every_ = p.get<int>("keep_every");
    twice_ = p.get<bool>("twice");
    publish_on_ = p.get<std::string>("publish_on");
  }
  void process(Context& ctx) override {
    if (loan_) {
      Loaned<msg::Image> m = ctx.loan<msg::Image>("image");
      fill(*m, ctx);
      if (i_ % keep_every_ == 0) ctx.publish<msg::Image>(publish_on_, std::move(m));
      if (twice_) ctx.publish<msg::Image>("image", std::move(m));
    } else {
      auto m = std::make_shared<msg::Image>();
      fill(*m, ctx);
      ctx.publish<msg::Image>("image", std::move(m));
    }
    if (++i_ >= count_) ctx.end_of_stream();
  }

 private:
  // seq: the address of the image's storage, for ImageCheck.
  void fill(msg::Image& m, Context& ctx) const {
    fill_image(m, cv::Mat(480, 640, CV_8UC3, cv::Scalar(i_, 2 * i_, 3 * i_)));
    m.seq(reinterpret_cast<std::uintptr_t>(&m));
    m.stamp(make_time(ctx.now_ns()));
  }
  int count_ = 0, i_ = 0, keep_every_ = 1;
  bool loan_ = false, twice_ = false;
  std::string publish_on_ = "image";
};

class ImageCheck : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Counts images that arrive as the very object their source made.");
    s.input<msg::Image>("image", "frames");
    s.param("path", "", "output file: one line 'same pixel' per image");
  }
  void configure(const Params& p, Context&) override { out_.open(p.get<std::string>("path")); }
  void process(Context& ctx) override {
    auto m = ctx.input<msg::Image>("image");
    const cv::Mat v = image_view(*m);
    out_ << (m->seq() == reinterpret_cast<std::uintptr_t>(m.get())) << ' ' << int(v.at<cv::Vec3b>(10, 10)[2]) << '\n';
  }

 private:
  std::ofstream out_;
};

}  // namespace tipflow::test

TIPFLOW_COMPONENT(tipflow::test::CounterSource, "counter_source")
TIPFLOW_COMPONENT(tipflow::test::Relay, "relay")
TIPFLOW_COMPONENT(tipflow::test::Accumulator, "accumulator")
TIPFLOW_COMPONENT(tipflow::test::Recorder, "recorder")
TIPFLOW_COMPONENT(tipflow::test::Thrower, "thrower")
TIPFLOW_COMPONENT(tipflow::test::Burst, "burst")
TIPFLOW_COMPONENT(tipflow::test::PairRecorder, "pair_recorder")
TIPFLOW_COMPONENT(tipflow::test::PoseSource, "pose_source")
TIPFLOW_COMPONENT(tipflow::test::ImageSource, "image_source")
TIPFLOW_COMPONENT(tipflow::test::ImageCheck, "image_check")
