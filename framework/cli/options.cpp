#include "options.hpp"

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

}  // namespace tipflow::cli
