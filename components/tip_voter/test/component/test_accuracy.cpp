// The accuracy target of the perception issue, on simulated sequences made
// here with seeds the robust settings were not tuned on: people walking
// behind, the tool turned as an exploring robot turns it.
#include <catch2/catch.hpp>

#include <numbers>
#include <numeric>

#include "perception_eval.hpp"
#include "perception_run.hpp"
#include <opencv2/imgproc.hpp>

#include "tipflow/framework/image.hpp"
#include "tipflow/sequence_io/estimate.hpp"
#include "tipflow/sequence_io/sequence_writer.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

using namespace tipflow::perception_test;
namespace pe = tipflow::perception_eval;

namespace {

// The sequence's true tip in {H} (the test reads the truth; the commands never do).
Eigen::Vector3d truth_tip(const std::filesystem::path& seq) {
  namespace sio = tipflow::sequence_io;
  sio::ReadOptions ro;
  ro.load_truth = true;
  const auto truth = sio::read_sequence(seq, ro).truth.tip_hand;
  REQUIRE(truth.has_value());
  return *truth;
}

// tipflow estimate on a detections file -> the distance of its tip_hand from
// the sequence's truth [m].
double estimate_error(const std::filesystem::path& seq, const std::filesystem::path& csv,
                      const std::filesystem::path& out, const std::string& args = "") {
  const CliResult r =
      tipflow_cli("estimate " + seq.string() + " --detections " + csv.string() + " --out " + out.string() + args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return (tipflow::sequence_io::read_estimate(out).tip_hand - truth_tip(seq)).norm();
}

// A simulated sequence of `spec` written under dir/name, `tipflow detect`
// run on it with `args`, and the detections scored against its truth.
struct SimDetection {
  std::filesystem::path seq, csv;
  pe::Score score;
};

SimDetection detect_sim(const std::filesystem::path& dir, const std::string& name, const pe::SimSequenceSpec& spec,
                        const std::string& args, std::string* output = nullptr) {
  SimDetection d{dir / name, dir / (name + ".csv"), {}};
  pe::write_sim_sequence(d.seq, spec);
  const CliResult r =
      tipflow_cli("detect " + d.seq.string() + " " + args + " --out " + d.csv.string() + " --progress off");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  if (output) *output = r.output;
  d.score = pe::score_detections(d.seq, d.csv);
  return d;
}

// `tipflow detect` once more on d's sequence, with `args`, into `name`.csv
// in `dir`, then the 3D error [m] of the estimate from those detections
// (into `name`.yaml; `estimate_args` for tipflow estimate).
struct Again {
  CliResult detect;
  double error = 0;
};
Again detect_and_estimate_again(const SimDetection& d, const std::filesystem::path& dir, const std::string& name,
                                const std::string& args, const std::string& estimate_args = "") {
  const auto csv = dir / (name + ".csv");
  Again a{tipflow_cli("detect " + d.seq.string() + " " + args + " --out " + csv.string() + " --progress off")};
  INFO(a.detect.output);
  REQUIRE(a.detect.exit_code == 0);
  a.error = estimate_error(d.seq, csv, dir / (name + ".yaml"), estimate_args);
  return a;
}

// A simulated sequence of `spec` in a fresh directory `dir_name`, `tipflow
// detect` run on it (default options, or `args`), its report checked for
// `note`, and the 3D error [m] of the estimate from its detections.
struct Noted {
  std::filesystem::path dir;
  SimDetection d;
  double error = 0;
  std::string output;  // tipflow detect's report
};
Noted detect_noting(const std::string& dir_name, const std::string& name, const pe::SimSequenceSpec& spec,
                    const std::string& note, const std::string& args = "") {
  Noted n{temp_dir(dir_name), {}, 0, {}};
  n.d = detect_sim(n.dir, name, spec, args, &n.output);
  INFO(n.output);
  CHECK(n.output.find(note) != std::string::npos);
  n.error = estimate_error(n.d.seq, n.d.csv, n.dir / (name + ".yaml"));
  return n;
}

// How many of s's frames show the truth's tip, each checked to project
// within 0.01 px of that frame's truth pixel.
int truth_projects(const tipflow::sequence_io::Sequence& s) {
  REQUIRE(s.truth.tip_hand.has_value());
  int projected = 0;
  for (const auto& f : s.frames) {
    if (!f.truth_tip_px) continue;
    const Eigen::Vector3d p = (f.T_cam_hand * s.truth.tip_hand->homogeneous()).head<3>();
    const Eigen::Vector2d px((s.camera.K * p).head<2>() / p.z());
    CHECK((px - *f.truth_tip_px).norm() < 0.01);
    ++projected;
  }
  return projected;
}

pe::SimSequenceSpec sim_spec(const std::string& tool, std::uint64_t seed, int frames, double duration_s,
                             int width = 640, int height = 480) {
  pe::SimSequenceSpec spec;
  spec.tool = tool;
  spec.seed = seed;
  spec.frames = frames;
  spec.duration_s = duration_s;
  spec.width = width;
  spec.height = height;
  return spec;
}

// A 60-frame 320x240 sequence held as the shared sample's renderer holds its
// brush: {H}'s origin 8.8 cm beside the grip and 3.4 cm out along the tool,
// the hand turned about that origin (tipflow_perception_eval make
// --hand-frame -0.088,-0.004,0.034,0,0,0 --turn-about hand).
pe::SimSequenceSpec sample_geometry_spec(const std::string& tool, std::uint64_t seed) {
  pe::SimSequenceSpec spec = sim_spec(tool, seed, 60, 4.0, 320, 240);
  spec.T_grip_hand.translation() = Eigen::Vector3d(-0.088, -0.004, 0.034);
  spec.turn_about_hand = true;
  return spec;
}

// A 60-frame 320x240 sequence turned about a random hand frame's origin
// 4-12 cm beside the grip, that frame keeping the grip's orientation
// (tipflow_perception_eval make --hand-frame random --turn-about hand).
pe::SimSequenceSpec turned_spec(const std::string& tool, std::uint64_t seed) {
  pe::SimSequenceSpec spec = sim_spec(tool, seed, 60, 4.0, 320, 240);
  spec.T_grip_hand = pe::random_hand_frame(seed);
  spec.T_grip_hand.linear().setIdentity();
  spec.turn_about_hand = true;
  return spec;
}

// The shared sample's own hand motion, replayed (its poses, times and
// camera), with the tool held where its renderer holds its brush: along +y
// of {H}, the grip 10 cm beside the origin; the motion turned by up to
// `turn_deg` about the line of sight, drawn from the seed
// (tipflow_perception_eval make --poses-from ../shared/samples/brush-320x240
// --hand-frame -0.103,0.003,0.035,90,0,0 --replay-turn DEG).
pe::SimSequenceSpec sample_motion_spec(const std::string& tool, std::uint64_t seed, double turn_deg) {
  pe::SimSequenceSpec spec = sim_spec(tool, seed, 0, 0.0);
  spec.poses_from = TIPFLOW_SAMPLE_DIR;
  spec.replay_turn_deg = turn_deg;
  spec.T_grip_hand.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  spec.T_grip_hand.translation() = Eigen::Vector3d(-0.103, 0.003, 0.035);
  return spec;
}

// sample_motion_spec with the dark gripper for a hand (--hand gripper).
pe::SimSequenceSpec gripper_motion_spec(const std::string& tool, std::uint64_t seed, double turn_deg) {
  pe::SimSequenceSpec spec = sample_motion_spec(tool, seed, turn_deg);
  spec.hand = "gripper";
  return spec;
}

// The shared sample's poses and times, its camera twice the size (K scaled
// as the camera component scales it, blank frames): a source for replaying
// its motion at 640x480 (as tipflow_perception_eval make --poses-from a
// sample scaled twice).
std::filesystem::path sample_motion_640(const std::filesystem::path& dir) {
  namespace sio = tipflow::sequence_io;
  sio::ReadOptions ro;
  ro.check_images = false;
  const sio::Sequence src = sio::read_sequence(TIPFLOW_SAMPLE_DIR, ro);
  sio::CameraInfo camera = src.camera;
  camera.width *= 2;
  camera.height *= 2;
  camera.K(0, 0) *= 2;
  camera.K(0, 1) *= 2;
  camera.K(1, 1) *= 2;
  camera.K(0, 2) = tipflow::resized_pixel(camera.K(0, 2), 2.0);
  camera.K(1, 2) = tipflow::resized_pixel(camera.K(1, 2), 2.0);
  sio::SequenceWriter w(dir, camera);
  const cv::Mat blank(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  for (const auto& f : src.frames) {  // the truth's pixels left out: they are the sample's
    sio::Frame g;
    g.t = f.t;
    g.T_cam_hand = f.T_cam_hand;
    g.joints = f.joints;
    w.add(g, blank);
  }
  w.finish();
  return dir;
}

// sample_motion_spec at 640x480: its source written in a directory of its
// own beside `dir_name`'s (detect_noting makes that one afresh).
pe::SimSequenceSpec sample_motion_640_spec(const std::string& tool, std::uint64_t seed, double turn_deg,
                                           const std::string& dir_name) {
  pe::SimSequenceSpec spec = sample_motion_spec(tool, seed, turn_deg);
  spec.poses_from = sample_motion_640(temp_dir(dir_name + "_source"));
  return spec;
}

}  // namespace

TEST_CASE("robust multi-scale: first candidate hits >= 80 % of visible frames, median scale 0.7-1.4 (broad tips)") {
  const auto dir = temp_dir("accuracy");
  for (const std::string tool : {"bottle", "cup", "brush"}) {
    const pe::Score s = detect_sim(dir, tool, sim_spec(tool, 11, 150, 11.0), "--detector multiscale").score;
    CAPTURE(tool, s.visible, s.first_hit_rate(), s.top5_hit_rate(), s.median_scale_ratio);
    CHECK(s.visible > 100);
    CHECK(s.first_hit_rate() >= 0.8);
    CHECK(s.median_scale_ratio >= 0.7);
    CHECK(s.median_scale_ratio <= 1.4);
  }
}


TEST_CASE("robust multi-scale on a sharp tip: first candidate hits >= 80 %, the estimate within 10 mm of the blade") {
  const auto dir = temp_dir("accuracy_sharp");
  const auto d = detect_sim(dir, "screwdriver", sim_spec("screwdriver", 11, 150, 11.0), "--detector multiscale");
  CAPTURE(d.score.visible, d.score.first_hit_rate(), d.score.top5_hit_rate());
  CHECK(d.score.first_hit_rate() >= 0.8);
  CHECK(estimate_error(d.seq, d.csv, dir / "e.yaml") < 0.010);
}

TEST_CASE("robust detect then estimate on the shared sample: the tip within 10 mm, the end correction is what gets it there") {
  const std::filesystem::path sample = TIPFLOW_SAMPLE_DIR;
  const auto dir = temp_dir("accuracy_sample");
  const CliResult r = tipflow_cli("detect " + sample.string() + " --out " + (dir / "d.csv").string() + " --progress off");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("tool end: disc centre") != std::string::npos);
  // Its 320 px frames show both sides of the brush near its end: no second
  // look at them enlarged (whose passes went to something 12 cm beside it).
  CHECK(r.output.find("show both sides of the tool near its end: no second look") != std::string::npos);
  CHECK(r.output.find("looking again") == std::string::npos);
  // Its end shows its outline: no re-detection from another optimum.
  CHECK(r.output.find("runs on out of view") == std::string::npos);
  const double with = estimate_error(sample, dir / "d.csv", dir / "e.yaml");
  const CliResult n = tipflow_cli("detect " + sample.string() + " --end-correction 0 --out " +
                                  (dir / "n.csv").string() + " --progress off");
  REQUIRE(n.exit_code == 0);
  // Without the move to the tool's end there is no end to compare a second look at,
  // nor one that shows no outline or was not found: no retry from another optimum.
  CHECK(n.output.find("looking again") == std::string::npos);
  CHECK(n.output.find("re-detecting from") == std::string::npos);
  CHECK(n.output.find("keeping the first detections") == std::string::npos);
  // Nor with edge-max, which makes no such move either.
  const CliResult em = tipflow_cli("detect " + sample.string() + " --detector edge-max --out " +
                                   (dir / "em.csv").string() + " --progress off");
  INFO(em.output);
  REQUIRE(em.exit_code == 0);
  CHECK(em.output.find("re-detecting from") == std::string::npos);
  CHECK(em.output.find("keeping the first detections") == std::string::npos);
  const double without = estimate_error(sample, dir / "n.csv", dir / "n.yaml");
  CAPTURE(with, without);
  CHECK(with < 0.010);
  CHECK(with < without);
}

TEST_CASE("tipflow detect on frames larger than msg::Image holds: resized for detection, rows in the sequence's pixels") {
  namespace sio = tipflow::sequence_io;
  const std::filesystem::path sample = TIPFLOW_SAMPLE_DIR;
  const auto dir = temp_dir("accuracy_large");
  sio::ReadOptions ro;
  ro.load_truth = true;
  const sio::Sequence small = sio::read_sequence(sample, ro);
  // The sample at 5x: 1600x1200 BGR, more than msg::Image's 1280x960x3 bytes.
  const double k = 5.0;
  sio::CameraInfo cam = small.camera;
  cam.width = static_cast<int>(small.camera.width * k);
  cam.height = static_cast<int>(small.camera.height * k);
  cam.K(0, 0) *= k;
  cam.K(1, 1) *= k;
  cam.K(0, 2) = tipflow::original_pixel(small.camera.K(0, 2), 1.0 / k);
  cam.K(1, 2) = tipflow::original_pixel(small.camera.K(1, 2), 1.0 / k);
  REQUIRE(tipflow::fit_scale(cam.width, cam.height) < 1.0);
  const auto seq = dir / "large";
  {
    sio::SequenceWriter w(seq, cam);
    for (std::size_t i = 0; i < small.frames.size(); ++i) {
      sio::Frame f = small.frames[i];
      f.truth_tip_px = Eigen::Vector2d(tipflow::original_pixel(f.truth_tip_px->x(), 1.0 / k),
                                       tipflow::original_pixel(f.truth_tip_px->y(), 1.0 / k));
      f.truth_tip_radius_px = *f.truth_tip_radius_px * k;
      cv::Mat big;
      cv::resize(small.load_image(i), big, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_LINEAR);
      w.add(f, big);
    }
    w.finish(small.truth);
  }
  for (const int max_width : {0, 640}) {
    const auto csv = dir / ("d" + std::to_string(max_width) + ".csv");
    const CliResult r = tipflow_cli("detect " + seq.string() + " --max-width " + std::to_string(max_width) + " --out " +
                                    csv.string() + " --progress off");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const pe::Score s = pe::score_detections(seq, csv);
    CAPTURE(max_width, s.first_hit_rate(), s.median_scale_ratio);
    CHECK(s.first_hit_rate() >= 0.7);  // hits are scored in the large frames' pixels
    CHECK(s.median_scale_ratio > 0.5);
    CHECK(s.median_scale_ratio < 2.0);
  }
}

TEST_CASE("tipflow detect on a fast exploration (60 frames in 15 s) searches wider, and --set reaches edge motion") {
  // 15-20 px of hand motion per frame: past block matching's +-7 px. The
  // half-resolution level keeps the tip at full size (scaling the frames
  // down instead gave 38 % first hits and 12 mm here).
  const auto dir = temp_dir("accuracy_fast");
  // A --set for edge motion must reach pass 1, and not trip the later passes,
  // which replay pass 1's edges and have no edge-motion component.
  std::string output;
  const auto d = detect_sim(dir, "fast", sim_spec("brush", 6, 60, 15.0), "--set edges.search_radius=7", &output);
  CHECK_THAT(output, Catch::Contains("block matching searches"));
  CAPTURE(d.score.first_hit_rate(), d.score.median_scale_ratio);
  CHECK(d.score.first_hit_rate() >= 0.8);
  CHECK(estimate_error(d.seq, d.csv, dir / "fast.yaml") < 0.010);
}

namespace {

// The shared sample's frames `order` (indices into it), as a sequence of
// their own in dir/name: poses, truth and images as they were, the times
// re-spaced as the sample's own, increasing.
std::filesystem::path sample_part(const std::filesystem::path& dir, const std::string& name,
                                  const std::vector<std::size_t>& order) {
  namespace sio = tipflow::sequence_io;
  sio::ReadOptions ro;
  ro.load_truth = true;
  const sio::Sequence sample = sio::read_sequence(TIPFLOW_SAMPLE_DIR, ro);
  const auto seq = dir / name;
  sio::SequenceWriter w(seq, sample.camera);
  const double dt = (sample.frames.back().t - sample.frames.front().t) / (sample.frames.size() - 1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    REQUIRE(order[k] < sample.frames.size());
    sio::Frame f = sample.frames[order[k]];
    f.t = sample.frames.front().t + dt * static_cast<double>(k);
    w.add(f, sample.load_image(order[k]));
  }
  w.finish(sample.truth);
  return seq;
}

// `tipflow detect` on seq with `args` into dir/name.csv, then the 3D error
// [m] of the estimate from those detections (dir/name.yaml).
Again detect_and_estimate(const std::filesystem::path& seq, const std::filesystem::path& dir, const std::string& name,
                          const std::string& args = "") {
  const auto csv = dir / (name + ".csv");
  Again a{tipflow_cli("detect " + seq.string() + " " + args + " --out " + csv.string() + " --progress off")};
  INFO(a.detect.output);
  REQUIRE(a.detect.exit_code == 0);
  a.error = estimate_error(seq, csv, dir / (name + ".yaml"));
  return a;
}

}  // namespace

TEST_CASE("tipflow detect on the shared sample's first 40 frames: a person walking behind does not move with the hand") {
  // Pass 1's most distal well-supported optimum lines up with candidates on
  // a person walking behind, top left (14 frames, 0.29 m from the hand
  // origin; the brush's tip explains 20): followed, the estimate was 179 mm
  // off. The edges near it move as it would in 5 of the 20 frame pairs that
  // tell.
  const auto dir = temp_dir("accuracy_walker");
  std::vector<std::size_t> first(40);
  std::iota(first.begin(), first.end(), std::size_t{0});
  const auto seq = sample_part(dir, "first40", first);
  const Again with = detect_and_estimate(seq, dir, "d");
  INFO(with.detect.output);
  CHECK(with.detect.output.find("does not move with the hand") != std::string::npos);
  const Again without = detect_and_estimate(seq, dir, "n", "--hand-motion off");
  CHECK(without.detect.output.find("move with") == std::string::npos);
  CAPTURE(with.error, without.error);
  CHECK(with.error < 0.010);
  CHECK(without.error > 0.1);
}

TEST_CASE("tipflow detect on the shared sample's first 30 frames: the person is every optimum, estimated again without him") {
  // Pass 1's three well-supported optima all lie on the person walking
  // behind (the brush's tip explains 11 frames, but no search start found
  // it); none moves with the hand. Without the candidates near them the
  // estimate is the brush's tip (174 mm off before).
  const auto dir = temp_dir("accuracy_walker30");
  std::vector<std::size_t> first(30);
  std::iota(first.begin(), first.end(), std::size_t{0});
  const Again a = detect_and_estimate(sample_part(dir, "first30", first), dir, "d");
  INFO(a.detect.output);
  CHECK(a.detect.output.find("estimated again without the candidates near those") !=
        std::string::npos);
  CAPTURE(a.error);
  CHECK(a.error < 0.010);
}

TEST_CASE("tipflow detect on the shared sample in reverse order: edge-max's optimum along the first views' rays is the tip's") {
  // Edge-max's pass 1 has the tip (35 frames) and a point 0.1 m farther out
  // along the line of sight of the first half of the frames (31 frames, 27
  // of them by the tip's own candidates); taken as the more distal tip, the
  // estimate was 153 mm off (estimator: Config::shared_detections).
  const auto dir = temp_dir("accuracy_reversed");
  std::vector<std::size_t> back(60);
  std::iota(back.rbegin(), back.rend(), std::size_t{0});
  const Again a = detect_and_estimate(sample_part(dir, "reversed", back), dir, "d");
  CAPTURE(a.error);
  CHECK(a.error < 0.010);
}

TEST_CASE("tipflow detect at 320x240, 60 frames in 4 s like the shared sample: within 10 mm") {
  // The re-detection prior is given for 640 px wide frames; unscaled at
  // 320 px it let passes 2 and 3 drift onto the bottle's shoulder (13 mm).
  const auto dir = temp_dir("accuracy_qvga");
  const auto d = detect_sim(dir, "qvga", sim_spec("bottle", 9, 60, 4.0, 320, 240), "");
  CAPTURE(d.score.first_hit_rate());
  CHECK(d.score.first_hit_rate() >= 0.8);
  CHECK(estimate_error(d.seq, d.csv, dir / "qvga.yaml") < 0.010);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver whose blade's end the small frames lose: the enlarged look finds it") {
  // The blade is about 1.5 px wide and its last centimetres give no Canny
  // edges at 320 px: the first look's estimate ends on the shaft. At 480 px
  // the passes find the end, farther out along the same tool.
  const Noted sd = detect_noting("accuracy_small_frames", "screwdriver", sim_spec("screwdriver", 106, 60, 4.0, 320, 240),
                                 "writing its detections");
  const double with = sd.error;
  const Again off = detect_and_estimate_again(sd.d, sd.dir, "off", "--small-frames off");
  CHECK(off.detect.output.find("looking again") == std::string::npos);
  const double without = off.error;
  CAPTURE(with, without);
  CHECK(with < 0.010);
  CHECK(without > 0.015);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver whose first end lies beside the blade: the enlarged look's clearer end is taken") {
  // Not farther out (1 mm), but its end's outline shows in far more frames
  // (57 of 59 against 31): the first look's end lay off to the blade's side.
  const Noted sd = detect_noting("accuracy_clearer", "screwdriver", sim_spec("screwdriver", 115, 60, 4.0, 320, 240),
                                 "against the first look's");
  const double without = detect_and_estimate_again(sd.d, sd.dir, "first", "--small-frames off").error;
  CAPTURE(sd.error, without);
  CHECK(sd.error < 0.005);
  CHECK(without > 0.008);
}

TEST_CASE("tipflow detect on a wide cup: the images show no axis, the rim's circle puts the tip within 5 mm") {
  // The voter's disc sits on the cup's body and its rim and print outvote
  // its sides; the rim is a circle in the hand frame that every frame shows.
  const Noted cup = detect_noting("accuracy_cup", "cup", sim_spec("cup", 31, 100, 7.5), "the end's rim instead");
  const double with = cup.error;
  // Along the tool, the end is the rolled lip's top, not the thin circle's
  // place at the lip's mid-height (about 1.0 mm lower on this cup, 1.1-2.1 mm on
  // 19 others).
  const Eigen::Vector3d truth = truth_tip(cup.d.seq);
  const double along =
      (tipflow::sequence_io::read_estimate(cup.dir / "cup.yaml").tip_hand - truth).dot(truth.normalized());
  const double without = detect_and_estimate_again(cup.d, cup.dir, "off", "--end-rim off").error;
  CAPTURE(with, along, without);
  CHECK(with < 0.005);
  CHECK(std::abs(along) < 0.0006);
  CHECK(without > 0.02);
}

TEST_CASE("tipflow detect on a bottle: the fit to every frame finds the mouth's face and the depth the median move misses") {
  // The mouth is a disc 14.5 mm in radius: seen tilted, the outline reaches
  // past its centre by R |sin tilt|, which the one move in {H} turns into
  // depth along the line of sight (7.3 mm off without the fit).
  // Its axis is agreed by fewer than half the frames, so by default the
  // mouth's rim, fitted beside it, is the end (correct_end): the fit is
  // measured with the rim off, and the default is as close.
  const auto dir = temp_dir("accuracy_face");
  std::string output;
  const SimDetection d = detect_sim(dir, "bottle", sim_spec("bottle", 7, 100, 7.0, 320, 240), "--end-rim off", &output);
  CHECK(output.find("fitted to every frame") != std::string::npos);
  const double with = estimate_error(d.seq, d.csv, dir / "bottle.yaml");
  const Again off = detect_and_estimate_again(d, dir, "off", "--end-rim off --end-fit off");
  INFO(off.detect.output);
  CHECK(off.detect.output.find("fitted to every frame") == std::string::npos);
  const double without = off.error;
  const Again rim = detect_and_estimate_again(d, dir, "rim", "");
  CHECK(rim.detect.output.find("is doubtful") != std::string::npos);
  CAPTURE(with, without, rim.error);
  CHECK(with < 0.003);
  CHECK(without > 0.005);
  CHECK(rim.error < 0.003);
}

TEST_CASE("tipflow detect on a marker at 320x240: the voter's disc takes in the fist, a narrower window finds the axis") {
  // The marker's nib is 1-2 px across here: the voter's disc holds nib and
  // fist together, and through 3 of its radii the fingers hide the marker's
  // sides. The estimate stopped 15.7 mm short along the marker before.
  const Noted marker = detect_noting("accuracy_marker", "marker", sim_spec("marker", 8, 60, 4.0, 320, 240),
                                     "the axis seen through a window of");
  CAPTURE(marker.error);
  CHECK(marker.error < 0.010);
}

TEST_CASE("tipflow detect on a marker at 320x240 whose two sides near the end are the fist's: only the move along the axis") {
  // The voter's disc holds nib and fist; the "sides" near the end lie
  // 57 mm apart, the fist's: neither their midline nor the fit to every
  // frame, which would size the end from them, is used (on seed 116 the
  // midline moved the end 8.7 mm off the marker, 16.8 mm with the fit;
  // since the twenty-fourth session a narrower window finds that marker's
  // own sides). Along the axis alone the outline's end is the nib's.
  const Noted marker = detect_noting("accuracy_fist_sides", "marker", sim_spec("marker", 117, 60, 4.0, 320, 240),
                                     "lie 57 mm apart, wider than a tool's end (its end and the fist)");
  CAPTURE(marker.error);
  CHECK(marker.error < 0.005);
}

TEST_CASE("tipflow detect reads the end again in each frame's pixels: a marker's nib, short in the subsampled edges") {
  // With edge motion's 1000 edges, about 1 Canny edge in 17 on these
  // frames, the outline's farthest kept edge stops short of a thin end, and
  // the one rigid move in {H} leaves every frame short by as much. With each
  // frame's grey levels read along and across the tool near the end, the
  // estimate came 2.1 mm from the nib; without, 5.7 mm. (Robust detect now
  // keeps 2000 at this width, which leaves the end 2.5 mm short without the
  // reading; the 1000 keep the gap it closes measurable.)
  const Noted marker = detect_noting("accuracy_profile", "marker", sim_spec("marker", 44, 200, 15.0),
                                     "end in the images: the outline's end found in", "--max-edges 1000");
  const Again off = detect_and_estimate_again(marker.d, marker.dir, "off", "--end-profile off --max-edges 1000");
  CHECK(off.detect.output.find("end in the images") == std::string::npos);
  CAPTURE(marker.error, off.error);
  CHECK(marker.error < 0.0035);
  CHECK(off.error > 0.0045);
}

TEST_CASE("tipflow detect on a marker whose first estimate is the forearm: that end shows no outline, the next optimum's does") {
  // With no robot model given, the forearm (moving with the hand, running on
  // out of the frame) is pass 1's most distal well-supported optimum, 25 cm
  // from the marker's nib; read in the frames' pixels its end shows no
  // outline, and re-detection from the next optimum finds the marker's.
  // (Without the retry, the enlarged look now finds the nib too: the
  // forearm's "sides" near its end are as far apart as a fist's, which no
  // longer rules that look out; so both are off for the forearm's end.)
  const Noted m = detect_noting("accuracy_forearm", "marker", sim_spec("marker", 109, 60, 4.0, 480, 360),
                                "something that runs on out of view");
  const double without =
      detect_and_estimate_again(m.d, m.dir, "off", "--end-retry off --small-frames off").error;
  CAPTURE(m.error, without);
  CHECK(m.error < 0.010);
  CHECK(without > 0.1);
}

TEST_CASE("tipflow detect on a marker whose first retry reaches the fist's side: the retry whose end shows in more frames") {
  // 320x240: the forearm is pass 1's most distal optimum; the next, 70 mm
  // beside the marker on the fist's side, re-detects to an end whose outline
  // shows in 33-38 of 59 frames (taken before: 75 mm off); the one after,
  // on the nib, in 38-44. (11.3 mm before the twenty-fourth session; since,
  // the nib's axis is read through a narrower window, 27 deg off the
  // marker's, and the estimate is 15.5 mm off: a loss, measured in
  // docs/results-perception.md, but still the nib's retry, not the fist's.)
  const Noted m = detect_noting("accuracy_retry_share", "marker", sim_spec("marker", 103, 60, 4.0, 320, 240),
                                "the most frames of the retries");
  CAPTURE(m.error);
  CHECK(m.error < 0.02);
}

TEST_CASE("tipflow detect when the forearm is the first estimate's only well-supported optimum: estimated again without it") {
  // A 640x480 marker with edge motion's 1000 edges: pass 1's estimate has
  // no other well-supported optimum; its candidates less the forearm's
  // estimate the marker's. (With the 2000 edges robust detect now keeps at
  // this width, pass 1 starts on the marker itself, as the last check shows.)
  const Noted m = detect_noting("accuracy_forearm_only", "marker", sim_spec("marker", 119, 100, 7.5),
                                "something that runs on out of view", "--max-edges 1000");
  const double kept_by_width = detect_and_estimate_again(m.d, m.dir, "by_width", "").error;
  CAPTURE(m.error, kept_by_width);
  CHECK(m.error < 0.010);
  CHECK(kept_by_width < 0.005);
}

TEST_CASE("tipflow detect on a cup seen from below: a thin circle short of the share on edges is judged with its lip") {
  // Its rim's far half hides behind the near one: the thin circle has 29 %
  // of its points on edges (under 30 %), the lipped one 31 %.
  const Noted cup = detect_noting("accuracy_cup_below", "cup", sim_spec("cup", 120, 100, 7.5), "the end's rim instead");
  CAPTURE(cup.error);
  CHECK(cup.error < 0.003);
}

TEST_CASE("tipflow detect and estimate with the robot's body: the forearm leaving the frame is no tip") {
  // A 320x240 cup whose edge-max first estimate lies on the forearm, 18 cm
  // from the hand and so "more distal" than the cup's rim; taken, it put the
  // estimate 221 mm off. It lies 83 deg from the voter's, seen from the hand:
  // no tip farther out along the same tool, so it is refused. The robot
  // file's forearm capsule rules the forearm out as well, in detect's guiding
  // estimates and in the final one (eq 2's prior).
  const Noted cup =
      detect_noting("accuracy_body", "cup", sim_spec("cup", 8, 60, 4.0, 320, 240), "deg away from the voter's");
  const auto& d = cup.d;
  const auto& dir = cup.dir;
  const double without = cup.error;
  const std::string robot = " --robot-yaml " + std::string(TIPFLOW_SOURCE_DIR) + "/hal/robots/domo.yaml";
  const Again body = detect_and_estimate_again(d, dir, "body", robot, robot);
  INFO(body.detect.output);
  CHECK(body.detect.output.find("body volume 'torso' is not in the hand frame") != std::string::npos);
  const double with = body.error;
  CAPTURE(with, without);
  CHECK(without < 0.005);
  CHECK(with < 0.005);
  const CliResult bad = tipflow_cli("detect " + d.seq.string() + " --robot-yaml " + (dir / "none.yaml").string() +
                                    " --out " + (dir / "x.csv").string() + " --progress off");
  CHECK(bad.exit_code != 0);
  CHECK(bad.output.find("none.yaml") != std::string::npos);
}

TEST_CASE("tipflow detect at 320x240 on a bottle whose disc centre lies on its body: re-detected from the end, the axis agrees") {
  // The voter's disc sits on the bottle's broad body, 77 mm short of the
  // mouth; the edges there run every way and 12 of 59 frames agree on the
  // axis, which comes out 17 deg off: moved 81 mm along it, the end lands
  // 26 mm beside the mouth. Re-detected from that end, 30 frames agree.
  const Noted b = detect_noting("accuracy_relook", "bottle", sim_spec("bottle", 145, 60, 4.0, 320, 240),
                                "taking that look's end");
  const double without = detect_and_estimate_again(b.d, b.dir, "off", "--end-relook off").error;
  CAPTURE(b.error, without);
  CHECK(b.error < 0.005);
  CHECK(without > 0.015);
}

TEST_CASE("tipflow detect at 320x240 on a cup whose only end is a retry's rim: the rim, not a start that runs out of view") {
  // Pass 1's most distal optima lie on the forearm and beyond, and their
  // ends show no outline in either look; the enlarged look's second retry
  // reaches the cup's rim. Kept instead of the first start's detections,
  // which put the tip 0.3 m off.
  const Noted cup = detect_noting("accuracy_rim_retry", "cup", sim_spec("cup", 144, 60, 4.0, 320, 240),
                                  "reached a rim, on the edges at");
  CAPTURE(cup.error);
  CHECK(cup.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup whose first start shows no tool's end at all: the retries reach the rim") {
  // The voter's first estimate lies 0.17 m from the hand on the wrist's
  // side, where its strongest disc takes in the fist; the images there show
  // neither an axis along a tool nor a rim. That start is retried like one
  // whose end shows no outline, and a retry reaches the cup's rim (0.24 m
  // off before).
  const Noted cup = detect_noting("accuracy_no_end", "cup", sim_spec("cup", 157, 60, 4.0, 320, 240),
                                  "the images show neither an axis nor a rim there");
  CAPTURE(cup.error);
  CHECK(cup.error < 0.005);
}

TEST_CASE("simulated sequences in another hand frame: the same images, poses and truth that agree, the brush's tip found in both") {
  // tipflow_perception_eval make --hand-frame random: the poses and the truth
  // are given in a hand frame whose origin lies beside the tool's axis, as
  // the independent renderer's sample holds its brush. The images must not
  // change, and the truth must project onto every frame's truth pixel.
  namespace sio = tipflow::sequence_io;
  pe::SimSequenceSpec grip = sim_spec("brush", 166, 60, 4.0, 320, 240);
  pe::SimSequenceSpec other = grip;
  other.T_grip_hand = pe::random_hand_frame(166);
  const Eigen::Vector3d offset = other.T_grip_hand.translation();
  CHECK(offset.norm() >= 0.04);
  CHECK(offset.norm() <= 0.12);
  const Noted g = detect_noting("accuracy_hand_frame_grip", "grip", grip, "detections:");
  const Noted h = detect_noting("accuracy_hand_frame_other", "other", other, "detections:");
  sio::ReadOptions ro;
  ro.load_truth = true;
  const sio::Sequence a = sio::read_sequence(g.d.seq, ro), b = sio::read_sequence(h.d.seq, ro);
  REQUIRE(a.frames.size() == b.frames.size());
  REQUIRE(b.truth.tip_hand.has_value());
  // The tool's axis no longer runs through {H}'s origin: 7 deg from the ray
  // to the tip at least (the sample's: 27 deg).
  const Eigen::Vector3d axis = other.T_grip_hand.linear().transpose() * Eigen::Vector3d::UnitZ();
  CHECK(axis.dot(b.truth.tip_hand->normalized()) < std::cos(7.0 * M_PI / 180.0));
  for (std::size_t i = 0; i < b.frames.size(); ++i) CHECK(b.frames[i].image == a.frames[i].image);
  CHECK(truth_projects(b) > 40);
  for (const std::size_t i : {std::size_t{0}, std::size_t{30}, b.frames.size() - 1}) {
    cv::Mat d;
    cv::absdiff(a.load_image(i), b.load_image(i), d);
    CHECK(cv::norm(d, cv::NORM_INF) == 0.0);
  }
  CAPTURE(g.error, h.error);
  CHECK(g.error < 0.01);
  CHECK(h.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a marker in a hand frame beside it: the rim as wide as a fist sends it back to the nib's axis") {
  // The hand frame's origin lies 4.9 cm beside the marker's grip, so the
  // marker's own axis is 17-21 deg from the ray from that origin through
  // the voter's disc (the fist and the nib together). The narrower windows
  // see that axis but their 15 deg bound refused it, and the rim fit took an
  // 80 mm circle about the fist: 139 mm off. A rim that wide is the fist's;
  // the narrower windows are asked again under the 45 deg bound.
  pe::SimSequenceSpec spec = sim_spec("marker", 164, 60, 4.0, 320, 240);
  spec.T_grip_hand = pe::random_hand_frame(164);
  const Noted m = detect_noting("accuracy_fist_rim", "marker", spec, "is as wide as a fist");
  CAPTURE(m.error);
  CHECK(m.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a cup turned about a hand frame beside it: a rim beats the enlarged look's weak axis") {
  // Turned about {H}'s origin 4-12 cm beside the grip, as the shared
  // sample's renderer turns its hand. The first look fits the cup's own rim
  // (38 mm, 1.2 mm from the truth); the enlarged look's end rested on an
  // axis that 12-13 of 59 frames agree on, a tangent of the rim 49 mm away,
  // and the rules read from {H}'s origin (5 mm farther, 14 deg) took it.
  // The rim fitted beside that doubtful axis (correct_end) now puts the
  // enlarged look on the rim too; a rim against such an axis would beat it.
  const Noted c =
      detect_noting("accuracy_rim_weak_axis", "cup", turned_spec("cup", 165), "is doubtful (12 of 59 frames agree");
  CAPTURE(c.error);
  CHECK(c.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a marker in a hand frame beside it: a first look at the fist's rim is no end") {
  // The first look's only end is a rim 78 mm in radius about the fist; the
  // enlarged look finds the nib (its outline in 57 of 59 frames), 61 deg
  // from the first seen from {H}'s origin, and that angle kept the fist.
  pe::SimSequenceSpec spec = sim_spec("marker", 174, 60, 4.0, 320, 240);
  spec.T_grip_hand = pe::random_hand_frame(174);
  const Noted m = detect_noting("accuracy_first_fist_rim", "marker", spec, "as wide as a fist; the enlarged frames'");
  CAPTURE(m.error);
  CHECK(m.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a cup in a hand frame like the shared sample's: a rim beats an axis whose sides are the fist's") {
  // {H} as the independent renderer's: the grip 9 cm beside its origin and
  // 3 cm out from it, the hand turned about that origin. The first look
  // fits the cup's own rim (38 mm, on the edges at 62 % of its points); the
  // enlarged look's axis, which 31 of 59 frames agree on, has sides 119 mm
  // apart near its end, and it lay 48.5 mm off. The rim fitted beside that
  // doubtful axis (correct_end) now puts the enlarged look on the rim too.
  pe::SimSequenceSpec spec = sim_spec("cup", 180, 60, 4.0, 320, 240);
  spec.T_grip_hand.translation() = Eigen::Vector3d(-0.088, 0.004, -0.034);
  spec.turn_about_hand = true;
  const Noted c = detect_noting("accuracy_rim_fist_sides", "cup", spec, "the sides near the end 119 mm apart");
  CAPTURE(c.error);
  CHECK(c.error < 0.01);
}

TEST_CASE("simulated sequences turned about a hand frame beside the tool, their poses written in the grip frame") {
  // tipflow_perception_eval make --poses grip: the images of a hand turned
  // about {H}'s origin 9 cm beside the grip, as the shared sample's
  // renderer turns its hand, with the poses and the truth of the grip frame.
  namespace sio = tipflow::sequence_io;
  pe::SimSequenceSpec hand = sim_spec("brush", 176, 6, 0.4, 320, 240);
  hand.T_grip_hand.translation() = Eigen::Vector3d(-0.088, 0.004, -0.034);
  hand.turn_about_hand = true;
  pe::SimSequenceSpec grip = hand;
  grip.poses_in_grip = true;
  const auto dir = temp_dir("accuracy_poses_in_grip");
  pe::write_sim_sequence(dir / "hand", hand);
  pe::write_sim_sequence(dir / "grip", grip);
  sio::ReadOptions ro;
  ro.load_truth = true;
  const sio::Sequence a = sio::read_sequence(dir / "hand", ro), b = sio::read_sequence(dir / "grip", ro);
  REQUIRE(a.frames.size() == b.frames.size());
  REQUIRE(a.truth.tip_hand.has_value());
  REQUIRE(b.truth.tip_hand.has_value());
  // The grip frame's truth is the tool's own tip, on its axis; {H}'s is the
  // same point seen from the origin beside it.
  CHECK(b.truth.tip_hand->head<2>().norm() < 1e-9);
  CHECK((hand.T_grip_hand * *a.truth.tip_hand - *b.truth.tip_hand).norm() < 1e-9);
  for (std::size_t i = 0; i < b.frames.size(); ++i) {
    const Eigen::Matrix4d expected = a.frames[i].T_cam_hand * hand.T_grip_hand.inverse().matrix();
    CHECK((b.frames[i].T_cam_hand - expected).norm() < 1e-9);
    cv::Mat d;
    cv::absdiff(a.load_image(i), b.load_image(i), d);
    CHECK(cv::norm(d, cv::NORM_INF) == 0.0);
  }
  CHECK(truth_projects(b) == static_cast<int>(b.frames.size()));
}

TEST_CASE("tipflow detect at 320x240 on a cup held as the shared sample's renderer holds its brush: the rim over a doubtful axis") {
  // {H}'s origin 8.8 cm beside the grip and 3.4 cm out along the tool, the
  // hand turned about it. At the cup's mouth the ray from that origin lies
  // 45 deg from the cup's axis, and an axis across the cup (19 of 59 frames
  // agreeing, its "sides" 160 mm apart) passed the 45 deg test: 38.9 mm
  // off. The rim, fitted beside that doubtful axis, is the cup's own.
  const Noted c = detect_noting("accuracy_rim_over_axis_cup", "cup", sample_geometry_spec("cup", 192), "is doubtful");
  CAPTURE(c.error);
  CHECK(c.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a bottle whose axis few frames agree on: the mouth's rim puts the end on it") {
  // The axis the end was moved along leaned across the tool and the end
  // came out 13.7 mm off, beside the mouth; its rim, fitted beside that
  // axis, lies on the edges at over 45 % of its points.
  const Noted b = detect_noting("accuracy_rim_over_axis_bottle", "bottle", sim_spec("bottle", 171, 60, 4.0, 320, 240),
                                "is doubtful");
  CAPTURE(b.error);
  CHECK(b.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup held as the shared sample's renderer holds it: a rim whose normal lies 45 deg from the ray") {
  // As the cup-192 test above: at the mouth the ray from {H}'s origin lies
  // 45 deg from the cup's axis, and an axis across the cup (26 of 59 frames
  // agreeing, its "sides" 133 mm apart) is doubtful. The rim fitted beside
  // it kept its normal within 45 deg of that ray, and its best circle lay on
  // the edges at only 38 % of its points: the across-cup end stayed, 43.4 mm
  // off. Looked for widely (RimNormal::wide), the cup's own rim lies on them
  // at 54 %, its normal within 1 deg of the cup's axis.
  const Noted c = detect_noting("accuracy_rim_wide_normal_cup", "cup", sample_geometry_spec("cup", 195),
                                "is doubtful (26 of 59 frames agree");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver held as the shared sample's renderer holds it: the fist's sides are no reason to skip the enlarged look") {
  // The hand turns about {H}'s origin 8.8 cm beside the grip, so the fist
  // sweeps across the image nearly as fast as the blade, and the voter's
  // disc takes the fist with the shaft: the first look's end rests there,
  // 232 mm off, its "sides" near it 97 mm apart in most frames. Most frames
  // showing both sides used to rule the enlarged look out; sides as far
  // apart as the fist's no longer do, and the enlarged frames find the
  // blade's end (an axis 50 of 59 frames agree on, its outline in 40).
  const Noted s = detect_noting("accuracy_fist_sides_enlarged", "screwdriver", sample_geometry_spec("screwdriver", 194),
                                "the first look's end has sides 97 mm apart near it");
  CAPTURE(s.error);
  CHECK(s.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver held as the shared sample's renderer holds it: a rim behind the enlarged end's axis is no end") {
  // The first look ends on a 60 mm circle about the fist (207.8 mm off);
  // the enlarged frames find the blade's end on an axis 47 of 59 frames
  // agree on, 207 mm out along it from that circle. Seen from {H}'s origin
  // beside the tool that end was not "farther out along the same tool", and
  // the first look was kept; the tool running on past the rim now decides.
  const Noted s = detect_noting("accuracy_behind_axis", "screwdriver", sample_geometry_spec("screwdriver", 199),
                                "lies 207 mm behind the enlarged frames' end");
  CAPTURE(s.error);
  CHECK(s.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 in the grip frame: a fist's rim 198 mm behind the brush's end is no other object") {
  // The same images in the grip frame (poses written there): the first
  // look's end is a 58 mm circle about the fist, 11 mm from the grip, and
  // the enlarged frames' end, the brush's, lies 197 mm farther from the
  // hand: over the 50 mm reach that keeps a second look off other objects.
  // Along the brush's own axis the rim lies behind that end.
  pe::SimSequenceSpec spec = sample_geometry_spec("brush", 198);
  spec.poses_in_grip = true;
  const Noted b = detect_noting("accuracy_behind_axis_grip", "brush", spec, "lies 198 mm behind the enlarged frames' end");
  CAPTURE(b.error);
  CHECK(b.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a marker held as the shared sample's renderer holds it: a narrower window's axis where the disc's was weak") {
  // In the enlarged frames the voter's disc (59 mm) takes in the fist with
  // the marker's end, and its axis, 20 deg from the ray from {H}'s origin,
  // is one only 11 of 59 frames agree on. The marker's own axis lies 41 deg
  // from that ray: a 15 mm window finds it (41 of 59), and the first look's
  // end, on an axis 20 frames agree on, lies 197 mm behind it (202.8 mm off
  // before).
  const Noted m = detect_noting("accuracy_narrower_weak", "marker", sample_geometry_spec("marker", 347),
                                "the voter's disc of 59 mm showed one that only 11 of 59 frames agree on");
  CHECK_THAT(m.output, Catch::Contains("the tool runs on past it"));
  CAPTURE(m.error);
  CHECK(m.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: a narrower window's axis is no match for a rim") {
  // The enlarged frames' disc axis is weak (25 of 59), and an 11 mm window
  // on the cup's lip finds one that 36 of 59 frames agree on. Against the
  // first look's rim (40 mm, the cup's own) such an axis is doubtful: the
  // rim stays (the distance rule took the axis, 49.9 mm off).
  const Noted c = detect_noting("accuracy_narrower_rim", "cup", sample_motion_spec("cup", 308, 40.0),
                                "the enlarged frames' an axis seen only through a narrower window");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("simulated sequences replaying the shared sample's hand motion: its poses, times and camera, the tool where its brush is") {
  namespace sio = tipflow::sequence_io;
  sio::ReadOptions ro;
  ro.load_truth = true;
  const sio::Sequence src = sio::read_sequence(TIPFLOW_SAMPLE_DIR, ro);
  REQUIRE(src.truth.tip_hand.has_value());
  const auto dir = temp_dir("accuracy_replay");
  pe::write_sim_sequence(dir / "even", sample_motion_spec("brush", 2, 0.0));
  pe::write_sim_sequence(dir / "odd", sample_motion_spec("brush", 3, 0.0));
  pe::write_sim_sequence(dir / "turned", sample_motion_spec("brush", 4, 30.0));
  const sio::Sequence a = sio::read_sequence(dir / "even", ro), b = sio::read_sequence(dir / "odd", ro),
                      c = sio::read_sequence(dir / "turned", ro);
  const std::size_t n = src.frames.size();
  REQUIRE(a.frames.size() == n);
  REQUIRE(b.frames.size() == n);
  REQUIRE(c.frames.size() == n);
  CHECK(a.camera.width == src.camera.width);
  CHECK(a.camera.height == src.camera.height);
  CHECK((a.camera.K - src.camera.K).norm() < 1e-9);
  // The simulated brush lies where the sample's does in {H}: the same tip
  // within 3 mm, each visible frame's truth pixel its projection, and most
  // frames showing it.
  REQUIRE(a.truth.tip_hand.has_value());
  CHECK((*a.truth.tip_hand - *src.truth.tip_hand).norm() < 0.003);
  CHECK(truth_projects(a) > static_cast<int>(n) * 9 / 10);
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_turned = Eigen::Vector3d::Zero();
  const auto turn_of = [&](std::size_t i) -> Eigen::Matrix3d {
    return c.frames[i].T_cam_hand.block<3, 3>(0, 0) * src.frames[i].T_cam_hand.block<3, 3>(0, 0).transpose();
  };
  const Eigen::Matrix3d turn = turn_of(0);
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(a.frames[i].t == src.frames[i].t);
    CHECK(b.frames[i].t == src.frames[i].t);
    CHECK((a.frames[i].T_cam_hand - src.frames[i].T_cam_hand).norm() < 1e-9);
    // An odd seed plays the motion backwards.
    CHECK((b.frames[i].T_cam_hand - src.frames[n - 1 - i].T_cam_hand).norm() < 1e-9);
    mean_src += src.frames[i].T_cam_hand.block<3, 1>(0, 3);
    mean_turned += c.frames[i].T_cam_hand.block<3, 1>(0, 3);
    CHECK((turn_of(i) - turn).norm() < 1e-6);  // one rotation for the whole motion (the file keeps 9 digits)
  }
  // Turned about {H}'s mean place: that place stays, and the motion turns
  // by one rotation of at most 30 deg about the line of sight and 10 about
  // each image axis, and by some.
  const double turn_deg = Eigen::AngleAxisd(turn).angle() * 180.0 / std::numbers::pi;
  CAPTURE(turn_deg);
  CHECK((mean_turned - mean_src).norm() < 1e-9);
  CHECK(turn_deg <= 30.0 + 10.0 + 10.0 + 1e-6);
  CHECK(turn_deg > 0.1);
}

TEST_CASE("tipflow detect at 320x240 on a bottle in a dark gripper moved as the shared sample's renderer moves its brush: edge-max's start only deeper along the line of sight") {
  // A hand of another look than the fist (--hand gripper). Edge-max's first
  // estimate lies 62 mm behind the voter's, 9 deg from its line of sight:
  // farther from {H}'s origin, 10 cm beside the bottle, only by depth. As the
  // more distal start it ended 20.7 mm off; the voter's start is the mouth.
  const Noted b = detect_noting("accuracy_gripper_sight", "bottle", gripper_motion_spec("bottle", 407, 30.0),
                                "the same thing at another depth, not a farther end");
  CAPTURE(b.error);
  CHECK(b.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver moved as the shared sample's renderer moves its brush: the enlarged frames saw the sides the first look did not") {
  // The first look's end showed the screwdriver's two sides in no frame:
  // neither centred nor fitted to every frame, it lay 15 mm out along the
  // lines of sight. The enlarged frames' end, 4 mm nearer the hand on the
  // same tool, saw both sides in 6 of 59 frames and is the blade's end
  // (the distance rule kept the first look: 15.2 mm off).
  const Noted sd = detect_noting("accuracy_sides_enlarged", "screwdriver", sample_motion_spec("screwdriver", 356, 30.0),
                                 "the first look saw the tool's two sides near its end in no frame");
  CAPTURE(sd.error);
  CHECK(sd.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: the enlarged frames' clearer rim") {
  // The sample's own hand motion, the cup held where its brush is, 10 cm
  // beside {H}'s origin. The first look's rim is a 42 mm circle with 38 %
  // of its points on edges; the enlarged frames' is the cup's own, 39 mm
  // at 58 %: the rim clearly more on the edges is the end (sr4 cup-313,
  // 70.0 mm off before the rule). This test's first sequence, seed 302,
  // now finds the cup's rim in the first look: edge-max's start there lay
  // only deeper along the voter's line of sight, and is refused.
  const Noted c = detect_noting("accuracy_replay_rim_enlarged", "cup", sample_motion_spec("cup", 313, 30.0),
                                "the enlarged frames' end is a rim 39 mm in radius on the edges at 58 %");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: the first look's clearer rim") {
  // The other way round: the first look's rim is the cup's own (56 % of
  // its points on edges), the enlarged frames' a 57 mm circle at 33 %
  // lying 15 mm farther from {H}'s origin, which the distance rule took
  // (71.8 mm off).
  const Noted c = detect_noting("accuracy_replay_rim_first", "cup", sample_motion_spec("cup", 305, 40.0),
                                "the first look's end is a rim 39 mm in radius on the edges at 56 %");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: a clear rim smaller than the widest") {
  // The voter's disc, 24 mm, took in a part of the cup's end: its circle,
  // held to 0.6-1.4 of that, is a 31 mm one at 46 % of its points, 15 mm
  // off (sr9 cup-355: 15.3 mm off before the rule). From larger starts the
  // cup's own rim, 40 mm at 66 %, is the wider clear rim.
  const Noted c = detect_noting("accuracy_rim_widest", "cup", sample_motion_spec("cup", 355, 30.0),
                                "is a smaller one than the widest clear rim from larger starts");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: an unclear rim smaller than the widest") {
  // Both looks' rims near the ray were unclear circles of 19-24 mm (41-44 %
  // of their points on edges), 20 mm off, and no clear rim was found looked
  // for widely (sr11 cup-437: 19.8 mm off). From larger starts, the cup's
  // own rim.
  const Noted c = detect_noting("accuracy_rim_widest_unclear", "cup", sample_motion_spec("cup", 437, 30.0),
                                "is a smaller one than the widest clear rim from larger starts");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup in a dark gripper moved as the shared sample's renderer moves its brush: the wider of two looks' clear rims") {
  // The first look's rim is the cup's own, 40 mm at 59 % of its points; the
  // enlarged frames' a 10 mm circle at 50 %, 27 mm farther from {H}'s
  // origin, which the distance rule took (gr2 cup-409: 33.0 mm off).
  const Noted c = detect_noting("accuracy_rim_wider_look", "cup", gripper_motion_spec("cup", 409, 30.0),
                                "the wider clear rim; keeping the first look's detections");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup moved as the shared sample's renderer moves its brush: a clear rim wider than the other look's that is not") {
  // The first look's rim is the cup's own, 39 mm at 55 % of its points; the
  // enlarged frames' an 18 mm circle at 44 %, 25 mm off (sr10 cup-417). The
  // wider test asks only the wider rim to be clear. (On gr5 cup-431, where
  // it was first needed, the enlarged look now finds the cup's rim itself
  // from larger starts.)
  const Noted c = detect_noting("accuracy_rim_wider_unclear", "cup", sample_motion_spec("cup", 417, 30.0),
                                "the wider clear rim; keeping the first look's detections");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a cup in a dark gripper moved as the shared sample's renderer moves its brush: a clear rim against the fist's sides") {
  // The first look's end rests on an axis along the hand, its sides 83 mm
  // apart (the fist's), 51.5 mm off; the enlarged frames' end is the cup's
  // rim, 39 mm at 57 % of its points, which the branch of the fist's sides
  // refused as no thin tool's end (gr5 cup-432).
  const Noted c = detect_noting("accuracy_rim_fist_sides", "cup", gripper_motion_spec("cup", 432, 30.0),
                                ", a clear one; writing its detections");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 320x240 on a screwdriver moved as the shared sample's renderer moves its brush: a retry's end on the blade's axis over one shown in more frames") {
  // Enlarged, the first start's end runs on out of view (4 of 59 frames);
  // retry 1 reaches the blade's end, shown in 21 of 59 frames on an axis 39
  // agree on, and retry 2 the forearm's far end, shown in 28 of 56 on an
  // axis 17 agree on, its sides 76 mm apart. Kept for its share, the
  // forearm's end lay 311 mm off and the first look's stood (sr12
  // screwdriver-443: 78.4 mm off).
  const Noted sd = detect_noting("accuracy_retry_axis", "screwdriver", sample_motion_spec("screwdriver", 443, 30.0),
                                 "where a retry's end shown in more frames rests on a doubtful axis");
  CAPTURE(sd.error);
  CHECK(sd.error < 0.01);
}

TEST_CASE("tipflow detect at 320x240 on a cup turned about a hand frame beside it: no axis, the rim's normal looked for widely") {
  // The images show no axis along the cup; the rim looked for within 45 deg
  // of the ray from {H}'s origin lies on the edges at 33 % of its points
  // (9.1 mm off). Looked for widely, the cup's own rim lies on them at 53 %.
  const Noted c = detect_noting("accuracy_rim_no_axis_wide", "cup", turned_spec("cup", 167),
                                "the rim near the ray lies on the edges at only 33 % of its points, its normal looked for widely");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}

TEST_CASE("tipflow detect at 640x480 on a brush moved as the shared sample's renderer moves its brush: edges kept by the frames' width") {
  // Edge motion's 1000 edges of a 640x480 frame's 17,000 left the brush's
  // outline half the edges it has at 320x240: few frames agreed on an axis,
  // and the estimate ended 45 mm off on the bristles' side. Robust detect
  // keeps 1000 edges per 320 px of width: 2000 here.
  const Noted b = detect_noting("accuracy_edges_640", "brush", sample_motion_640_spec("brush", 315, 30.0, "accuracy_edges_640"),
                                "edge motion keeps 2000 edges per frame");
  CAPTURE(b.error);
  CHECK(b.error < 0.005);
}

TEST_CASE("tipflow detect at 640x480 on a cup moved as the shared sample's renderer moves its brush: the rim from larger starts") {
  // The axis found runs across the cup's mouth, its sides 43 mm apart: a
  // doubtful axis, so the rim is looked for. The voter's disc, on the cup's
  // body, is 20 mm in radius where the rim is 40 mm: its circle was held at
  // the top of the fit's range, 28 mm (40 % on edges), and the end stayed on
  // the axis, 40.9 mm off. From larger starts the rim itself is found.
  const Noted c = detect_noting("accuracy_rim_larger_640", "cup", sample_motion_640_spec("cup", 316, 30.0, "accuracy_rim_larger_640"),
                                "frames agree; the sides near the end 43 mm apart); the end's rim instead");
  CAPTURE(c.error);
  CHECK(c.error < 0.005);
}
