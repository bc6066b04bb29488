#pragma once

// Option parsing shared by the subcommands (Boost.Program_options).
#include <boost/program_options.hpp>
#include <iostream>
#include <string>

#include "commands.hpp"
#include <optional>

#include "tipflow/estimator/types.hpp"
#include "tipflow/framework/graph.hpp"
#include "tipflow/framework/registry.hpp"

namespace tipflow::cli {

namespace po = boost::program_options;

// Parses `args` against `desc` (and positional names); prints help and
// returns false when --help was given. Throws on bad options.
bool parse(const Args& args, const po::options_description& desc, const po::positional_options_description& pos,
           po::variables_map& vm, const std::string& usage_line);

// --plugin-path, repeatable: directories searched before the defaults.
void add_plugin_options(po::options_description& desc);
Registry& load_registry(const po::variables_map& vm);

// The options every graph command takes: the graph file, --set, --arg and
// --plugin-path; and loading + validating that graph, printing diagnostics
// (nullopt when it is invalid).
void add_graph_options(po::options_description& desc);
std::optional<ResolvedGraph> load_checked(const po::variables_map& vm);

// The value of an on|off option; std::invalid_argument naming it otherwise.
bool on_off(const po::variables_map& vm, const std::string& name);

// --robot-yaml, for the offline commands: the robot file whose hand-frame
// body volumes join the estimator's prior (eq 2). `whose` says which
// estimates' prior. Without it no body is assumed: a sequence may come from
// another robot.
void add_robot_option(po::options_description& desc, const std::string& whose);
// Its hand-frame volumes, empty without the option; the volumes in other
// frames are named on stderr, by `command`, as left out.
std::vector<estimator::BodyVolume> robot_hand_body(const po::variables_map& vm, const std::string& command);

}  // namespace tipflow::cli
