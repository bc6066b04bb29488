// tipflow calibrate-voter: the rotating half-plane calibration of the
// multi-scale voter (paper §4.1, n_theta and n_s of eq 9), written as the file
// the tip_voter component loads. With no options it reproduces the
// repository's default calibration.
#include "options.hpp"
#include "tipflow/tip_voter/calibration.hpp"

namespace tipflow::cli {
namespace {

namespace tv = tipflow::tip_voter;

void add_calibrate_options(po::options_description& desc, tv::Params& p, tv::CalibrationSettings& c) {
  desc.add_options()("help,h", "show this help")(
      "out,o", po::value<std::string>()->default_value(tv::default_calibration_file()),
      "calibration YAML to write (default: the repository's default file)")(
      "r-min", po::value(&p.r_min)->default_value(p.r_min), "smallest tip radius r_1 [px] (eq 3)")(
      "r-max", po::value(&p.r_max)->default_value(p.r_max), "largest tip radius r_c [px] (eq 3)")(
      "c", po::value(&p.c)->default_value(p.c), "number of planes; 0 = from --ratio (eq 5)")(
      "ratio", po::value(&p.ratio)->default_value(p.ratio), "desired r_{s+1}/r_s when c = 0 (eq 5)")(
      "beta", po::value(&p.beta)->default_value(p.beta), "bin length factor of l_s")(
      "blur-sigma", po::value(&p.blur_sigma)->default_value(p.blur_sigma), "Gaussian low-pass of eq 8 [bins]")(
      "blur-truncation", po::value(&p.blur_truncation)->default_value(p.blur_truncation), "FIR half-width [sigmas]")(
      "orientations", po::value(&c.orientations)->default_value(c.orientations), "n_theta bins over [-pi/2, pi/2)")(
      "offsets", po::value(&c.offsets)->default_value(c.offsets), "sub-pixel shifts of the half-plane boundary")(
      "canvas-width", po::value(&c.canvas_width)->default_value(c.canvas_width), "synthetic image width [px]")(
      "canvas-height", po::value(&c.canvas_height)->default_value(c.canvas_height), "synthetic image height [px]")(
      "half-length", po::value(&c.half_length)->default_value(c.half_length),
      "sample the ridges within this distance of the centre [px]");
}

}  // namespace

static int cmd_calibrate_voter(const Args& args) {
  tv::Params p;
  tv::CalibrationSettings settings;
  po::options_description desc("tipflow calibrate-voter options");
  add_calibrate_options(desc, p, settings);
  po::variables_map vm;
  try {
    if (!parse(args, desc, {}, vm, "tipflow calibrate-voter [--out FILE.yaml] [voter parameters]")) return 0;
    const std::string out = vm["out"].as<std::string>();
    const tv::Calibration cal = tv::calibrate(p, settings);
    tv::write_calibration(out, cal);
    std::cout << "wrote " << out << " (" << cal.n_s.size() << " planes, " << cal.n_theta.size() << " orientations)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "tipflow calibrate-voter: error: " << e.what() << "\n";
  }
  return 1;
}

TIPFLOW_CLI_COMMAND("calibrate-voter", "calibrate the multi-scale voter's n_theta and n_s (section 4.1)",
                    cmd_calibrate_voter, 45)

}  // namespace tipflow::cli
