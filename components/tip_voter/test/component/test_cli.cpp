// tipflow detect and tipflow calibrate-voter, end to end through the binary.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "perception_eval.hpp"
#include "perception_run.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

using namespace tipflow;
using namespace tipflow::perception_test;
namespace pe = tipflow::perception_eval;

namespace {

const std::string kSample = TIPFLOW_SAMPLE_DIR;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string detect_args(const std::string& seq, const std::string& detector, const std::string& mode,
                        const std::filesystem::path& out) {
  return "detect " + seq + " --detector " + detector + " --mode " + mode + " --out " + out.string() + " --progress off";
}

}  // namespace

TEST_CASE("tipflow detect on the shared sample: valid CSVs, paper one row per frame, robust beats paper") {
  const auto dir = temp_dir("detect_sample");
  const std::size_t n = sequence_io::read_sequence(kSample).frames.size();
  for (const std::string det : {"multiscale", "edge-max"}) {
    const auto paper_csv = dir / (det + "-paper.csv"), robust_csv = dir / (det + "-robust.csv");
    const CliResult p = tipflow_cli(detect_args(kSample, det, "paper", paper_csv));
    REQUIRE(p.exit_code == 0);
    const CliResult r = tipflow_cli(detect_args(kSample, det, "robust", robust_csv));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto paper = sequence_io::read_detections(paper_csv, n);
    const auto robust = sequence_io::read_detections(robust_csv, n);
    CHECK(paper.size() >= n - 1);  // the first frame has no motion
    for (const auto& f : paper) CHECK(f.candidates.size() == 1);
    for (const auto& f : robust) CHECK(f.candidates.size() <= 5);
    for (const auto& f : paper) CHECK(f.best().scale_px.has_value() == (det == "multiscale"));
    const pe::Score ps = pe::score_detections(kSample, paper_csv), rs = pe::score_detections(kSample, robust_csv);
    CAPTURE(det, ps.first_hit_rate(), rs.first_hit_rate(), rs.top5_hit_rate());
    CHECK(rs.first_hit_rate() > ps.first_hit_rate() + 0.3);
    CHECK(rs.first_hit_rate() >= 0.7);
  }
}

TEST_CASE("tipflow detect --debug-dir writes one overlay per frame") {
  const auto dir = temp_dir("detect_debug");
  const CliResult r = tipflow_cli(detect_args(kSample, "multiscale", "paper", dir / "d.csv") + " --debug-dir " +
                                  (dir / "debug").string());
  REQUIRE(r.exit_code == 0);
  CHECK(std::filesystem::exists(dir / "debug" / "000000.png"));
  CHECK(std::filesystem::exists(dir / "debug" / "000059.png"));
}

TEST_CASE("tipflow detect: errors name what is wrong") {
  const auto dir = temp_dir("detect_errors");
  const CliResult missing = tipflow_cli(detect_args("/nonexistent/seq", "multiscale", "paper", dir / "x.csv"));
  CHECK(missing.exit_code != 0);
  CHECK_THAT(missing.output, Catch::Contains("/nonexistent/seq"));
  const CliResult bad = tipflow_cli(detect_args(kSample, "hough", "paper", dir / "x.csv"));
  CHECK(bad.exit_code != 0);
  CHECK_THAT(bad.output, Catch::Contains("hough"));
  const CliResult mode = tipflow_cli(detect_args(kSample, "multiscale", "best", dir / "x.csv"));
  CHECK(mode.exit_code != 0);
  CHECK_THAT(mode.output, Catch::Contains("best"));
  CHECK_FALSE(std::filesystem::exists(dir / "x.csv"));
  // The frames' size is detect's own: set behind its back, the rows would be
  // mapped back to the wrong pixels.
  const CliResult size = tipflow_cli(detect_args(kSample, "multiscale", "robust", dir / "x.csv") +
                                     " --set camera.max_width=200");
  CHECK(size.exit_code != 0);
  CHECK_THAT(size.output, Catch::Contains("camera.max_width") && Catch::Contains("--max-width"));
  CHECK_FALSE(std::filesystem::exists(dir / "x.csv"));
  // So is the number of edges edge motion keeps: it follows the frames' width.
  const CliResult edges = tipflow_cli(detect_args(kSample, "multiscale", "robust", dir / "x.csv") +
                                      " --set edges.max_edges=4000");
  CHECK(edges.exit_code != 0);
  CHECK_THAT(edges.output, Catch::Contains("edges.max_edges") && Catch::Contains("--max-edges"));
  const CliResult negative =
      tipflow_cli(detect_args(kSample, "multiscale", "robust", dir / "x.csv") + " --max-edges -5");
  CHECK(negative.exit_code != 0);
  CHECK_THAT(negative.output, Catch::Contains("--max-edges"));
  CHECK_FALSE(std::filesystem::exists(dir / "x.csv"));
  const CliResult help = tipflow_cli("detect --help");
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.output, Catch::Contains("--debug-dir") && Catch::Contains("--mode"));
}

TEST_CASE("tipflow calibrate-voter reproduces the repository's default calibration") {
  const auto dir = temp_dir("calibrate");
  const CliResult r = tipflow_cli("calibrate-voter --out " + (dir / "cal.yaml").string());
  REQUIRE(r.exit_code == 0);
  const std::string def = std::string(TIPFLOW_SOURCE_DIR) + "/components/tip_voter/data/default_calibration.yaml";
  CHECK(slurp(dir / "cal.yaml") == slurp(def));
  const CliResult bad = tipflow_cli("calibrate-voter --out " + (dir / "bad.yaml").string() + " --r-min -1");
  CHECK(bad.exit_code != 0);
  CHECK_THAT(bad.output, Catch::Contains("r_min"));
}
