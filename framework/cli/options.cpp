#include "options.hpp"

#include "tipflow/estimator/robot_body.hpp"

namespace tipflow::cli {

bool parse(const Args& args, const po::options_description& desc, const po::positional_options_description& pos,
           po::variables_map& vm, const std::string& usage_line) {
  std::vector<std::string> rest(args.begin() + 1, args.end());
  po::store(po::command_line_parser(rest).options(desc).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: " << usage_line << "\n\n" << desc << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

void add_plugin_options(po::options_description& desc) {
  desc.add_options()("plugin-path", po::value<std::vector<std::string>>()->composing(),
                     "directory of component libraries, searched before the defaults (repeatable)");
}

Registry& load_registry(const po::variables_map& vm) {
  std::vector<std::filesystem::path> dirs;
  if (vm.count("plugin-path"))
    for (const auto& d : vm["plugin-path"].as<std::vector<std::string>>()) dirs.emplace_back(d);
  for (auto& d : Registry::default_search_path()) dirs.push_back(d);
  Registry& r = Registry::global();
  r.load_plugins(dirs);
  return r;
}

bool on_off(const po::variables_map& vm, const std::string& name) {
  const std::string v = vm[name].as<std::string>();
  if (v != "on" && v != "off") throw std::invalid_argument("--" + name + " is on or off");
  return v == "on";
}

void add_robot_option(po::options_description& desc, const std::string& whose) {
#ifdef TIPFLOW_HAL_ROBOTS_DIR
  const std::string domo = std::string(" (Domo's: ") + TIPFLOW_HAL_ROBOTS_DIR + "/domo.yaml)";
#else
  const std::string domo;
#endif
  desc.add_options()("robot-yaml", po::value<std::string>(),
                     ("robot file whose hand-frame body volumes (fist, forearm) join the prior of " + whose +
                      " (eq 2)" + domo +
                      ". Default: none - a sequence may come from another robot, whose hand the volumes would not "
                      "fit")
                         .c_str());
}

std::vector<estimator::BodyVolume> robot_hand_body(const po::variables_map& vm, const std::string& command) {
  if (!vm.count("robot-yaml")) return {};
  const estimator::RobotBody body = estimator::read_robot_body(vm["robot-yaml"].as<std::string>());
  for (const auto& name : body.skipped)
    std::cerr << "tipflow " + command + ": note: body volume '" + name + "' is not in the hand frame; left out\n";
  return body.hand;
}

}  // namespace tipflow::cli
