// tipflow_tip_voter_calibrate: writes the rotating half-plane calibration (section 4.1)
// for the default Params, or for the radii and plane count given on the command line.
#include <tipflow/tip_voter/calibration.hpp>

#include <boost/program_options.hpp>

#include <iostream>

namespace po = boost::program_options;
namespace tv = tipflow::tip_voter;

int main(int argc, char** argv) {
  tv::Params p;
  std::string out = tv::default_calibration_file();
  po::options_description opts("tipflow_tip_voter_calibrate options");
  opts.add_options()("help,h", "show this help")("output,o", po::value(&out)->default_value(out), "YAML file")(
      "r-min", po::value(&p.r_min)->default_value(p.r_min), "smallest radius, px")(
      "r-max", po::value(&p.r_max)->default_value(p.r_max), "largest radius, px")(
      "c", po::value(&p.c)->default_value(p.c), "planes (0 = from --ratio, eq 5)")(
      "ratio", po::value(&p.ratio)->default_value(p.ratio), "r_{s+1}/r_s")(
      "beta", po::value(&p.beta)->default_value(p.beta), "bin length factor")(
      "blur-sigma", po::value(&p.blur_sigma)->default_value(p.blur_sigma), "Gaussian sigma, bins")(
      "blur-truncation", po::value(&p.blur_truncation)->default_value(p.blur_truncation), "FIR half-width, sigmas");
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    if (vm.count("help")) {
      std::cout << opts << "\n";
      return 0;
    }
    po::notify(vm);
    const tv::Calibration cal = tv::calibrate(p);
    tv::write_calibration(out, cal);
    std::cout << "wrote " << out << " (" << cal.n_s.size() << " planes, " << cal.n_theta.size()
              << " orientations)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "tipflow_tip_voter_calibrate: " << e.what() << "\n";
    return 1;
  }
}
