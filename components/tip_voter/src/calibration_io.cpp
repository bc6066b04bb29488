// YAML storage of a Calibration together with the Params it was made for.
#include <tipflow/tip_voter/calibration.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

namespace tipflow::tip_voter {
namespace {

constexpr const char* kFormat = "tipflow-tip-voter-calibration/1";

template <typename T>
T read(const YAML::Node& node, const char* key, const std::string& path) {
  const YAML::Node value = node[key];
  if (!value) throw TipVoterError("calibration file " + path + ": missing key '" + key + "'");
  try {
    return value.as<T>();
  } catch (const YAML::Exception& e) {
    throw TipVoterError("calibration file " + path + ": key '" + key + "' is malformed: " + e.what());
  }
}

std::vector<double> read_positive(const YAML::Node& node, const char* key, std::size_t count,
                                  const std::string& path) {
  const auto values = read<std::vector<double>>(node, key, path);
  if (values.size() != count)
    throw TipVoterError("calibration file " + path + ": '" + key + "' has " + std::to_string(values.size()) +
                        " values, expected " + std::to_string(count));
  for (double v : values)
    if (!std::isfinite(v) || v <= 0.0)
      throw TipVoterError("calibration file " + path + ": '" + key + "' values must be positive");
  return values;
}

}  // namespace

void write_calibration(const std::string& path, const Calibration& cal) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "r_min" << YAML::Value << cal.params.r_min;
  out << YAML::Key << "r_max" << YAML::Value << cal.params.r_max;
  out << YAML::Key << "c" << YAML::Value << plane_count(cal.params);
  out << YAML::Key << "beta" << YAML::Value << cal.params.beta;
  out << YAML::Key << "blur_sigma" << YAML::Value << cal.params.blur_sigma;
  out << YAML::Key << "blur_truncation" << YAML::Value << cal.params.blur_truncation << YAML::EndMap;
  out << YAML::Key << "settings" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "orientations" << YAML::Value << cal.settings.orientations;
  out << YAML::Key << "offsets" << YAML::Value << cal.settings.offsets;
  out << YAML::Key << "canvas_width" << YAML::Value << cal.settings.canvas_width;
  out << YAML::Key << "canvas_height" << YAML::Value << cal.settings.canvas_height;
  out << YAML::Key << "half_length" << YAML::Value << cal.settings.half_length << YAML::EndMap;
  out << YAML::Key << "n_theta" << YAML::Value << YAML::Flow << cal.n_theta;
  out << YAML::Key << "n_s" << YAML::Value << YAML::Flow << cal.n_s << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw TipVoterError("cannot write calibration file " + path);
  file << "# n_theta[k] is for theta = -pi/2 + (k + 0.5) pi / N (eq 9); n_s[s - 1] for plane s.\n"
       << out.c_str() << "\n";
  if (!file) throw TipVoterError("failed writing calibration file " + path);
}

Calibration load_calibration(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw TipVoterError("cannot open calibration file " + path);
  } catch (const YAML::Exception& e) {
    throw TipVoterError("calibration file " + path + " is not valid YAML: " + e.what());
  }
  if (!root.IsMap() || read<std::string>(root, "format", path) != kFormat)
    throw TipVoterError("calibration file " + path + ": 'format' must be " + kFormat);
  Calibration cal;
  const YAML::Node p = root["params"];
  if (!p || !p.IsMap()) throw TipVoterError("calibration file " + path + ": missing map 'params'");
  cal.params.r_min = read<double>(p, "r_min", path);
  cal.params.r_max = read<double>(p, "r_max", path);
  cal.params.c = read<int>(p, "c", path);
  cal.params.beta = read<double>(p, "beta", path);
  cal.params.blur_sigma = read<double>(p, "blur_sigma", path);
  cal.params.blur_truncation = read<double>(p, "blur_truncation", path);
  try {
    validate(cal.params);
  } catch (const TipVoterError& e) {
    throw TipVoterError("calibration file " + path + ": " + e.what());
  }
  const YAML::Node st = root["settings"];
  if (!st || !st.IsMap()) throw TipVoterError("calibration file " + path + ": missing map 'settings'");
  cal.settings.orientations = read<int>(st, "orientations", path);
  cal.settings.offsets = read<int>(st, "offsets", path);
  cal.settings.canvas_width = read<int>(st, "canvas_width", path);
  cal.settings.canvas_height = read<int>(st, "canvas_height", path);
  cal.settings.half_length = read<double>(st, "half_length", path);
  if (cal.settings.orientations < 1)
    throw TipVoterError("calibration file " + path + ": settings.orientations must be positive");
  cal.n_theta = read_positive(root, "n_theta", static_cast<std::size_t>(cal.settings.orientations), path);
  cal.n_s = read_positive(root, "n_s", static_cast<std::size_t>(cal.params.c), path);
  return cal;
}

Calibration load_calibration(const std::string& path, const Params& expected) {
  Calibration cal = load_calibration(path);
  if (!same_voting_geometry(cal.params, expected))
    throw TipVoterError("calibration file " + path + " was made for other Params (r_min " +
                        std::to_string(cal.params.r_min) + ", r_max " + std::to_string(cal.params.r_max) + ", c " +
                        std::to_string(cal.params.c) + ", beta " + std::to_string(cal.params.beta) +
                        ", blur_sigma " + std::to_string(cal.params.blur_sigma) + "); expected r_min " +
                        std::to_string(expected.r_min) + ", r_max " + std::to_string(expected.r_max) + ", c " +
                        std::to_string(plane_count(expected)));
  return cal;
}

std::string default_calibration_file() { return TIPFLOW_TIP_VOTER_DATA_DIR "/default_calibration.yaml"; }

}  // namespace tipflow::tip_voter
