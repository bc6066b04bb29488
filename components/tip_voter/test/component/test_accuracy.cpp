// The accuracy target of the perception issue, on simulated sequences made
// here with seeds the robust settings were not tuned on: people walking
// behind, the tool turned as an exploring robot turns it.
#include <catch2/catch.hpp>

#include "perception_eval.hpp"
#include "perception_run.hpp"

using namespace tipflow::perception_test;
namespace pe = tipflow::perception_eval;

TEST_CASE("robust multi-scale: first candidate hits >= 80 % of visible frames, median scale 0.7-1.4 (broad tips)") {
  const auto dir = temp_dir("accuracy");
  for (const std::string tool : {"bottle", "cup", "brush"}) {
    pe::SimSequenceSpec spec;
    spec.tool = tool;
    spec.seed = 11;
    spec.frames = 150;
    spec.duration_s = 11.0;
    const auto seq = dir / tool;
    pe::write_sim_sequence(seq, spec);
    const auto csv = dir / (tool + ".csv");
    const CliResult r = tipflow_cli("detect " + seq.string() + " --detector multiscale --out " + csv.string() +
                                    " --progress off");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const pe::Score s = pe::score_detections(seq, csv);
    CAPTURE(tool, s.visible, s.first_hit_rate(), s.top5_hit_rate(), s.median_scale_ratio);
    CHECK(s.visible > 100);
    CHECK(s.first_hit_rate() >= 0.8);
    CHECK(s.median_scale_ratio >= 0.7);
    CHECK(s.median_scale_ratio <= 1.4);
  }
}
