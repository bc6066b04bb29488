// Section 4.1: empirical n_theta and n_s from a rotating half-plane.
#include <tipflow/tip_voter/calibration.hpp>
#include <tipflow/tip_voter/tip_voter.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace tipflow::tip_voter {
namespace {

constexpr double kPi = std::numbers::pi;

// Half the canvas side that the half-plane's samples, blur and crest need.
double needed_half_side(const CalibrationSettings& st, const Params& params) {
  const int l_max = bin_length(params, plane_count(params));
  const double blur_bins = params.blur_sigma > 0.0 ? std::ceil(params.blur_truncation * params.blur_sigma - 1e-9) : 0.0;
  return std::hypot(st.half_length, params.r_max) + (blur_bins + 2.0) * l_max;
}

void validate(const CalibrationSettings& st, const Params& params) {
  if (st.orientations < 4) throw TipVoterError("CalibrationSettings: orientations must be at least 4");
  if (st.offsets < 1) throw TipVoterError("CalibrationSettings: offsets must be at least 1");
  if (!std::isfinite(st.half_length) || st.half_length <= 0.0)
    throw TipVoterError("CalibrationSettings: half_length must be positive");
  // The farthest sample, plus the blur and the 3x3 crest, must stay inside the canvas and
  // away from the ends of the boundary line, which touch the canvas edge.
  const double needed = needed_half_side(st, params);
  if (st.canvas_width < 2 * needed || st.canvas_height < 2 * needed)
    throw TipVoterError("CalibrationSettings: canvas " + std::to_string(st.canvas_width) + "x" +
                        std::to_string(st.canvas_height) + " is too small for half_length and r_max; need " +
                        std::to_string(static_cast<int>(std::ceil(2 * needed))) + " pixels each way");
}

float crest(const cv::Mat1f& plane, double bx, double by) {
  const int x = static_cast<int>(std::lround(bx)), y = static_cast<int>(std::lround(by));
  float best = 0.0f;
  for (int j = std::max(0, y - 1); j <= std::min(plane.rows - 1, y + 1); ++j)
    for (int i = std::max(0, x - 1); i <= std::min(plane.cols - 1, x + 1); ++i) best = std::max(best, plane(j, i));
  return best;
}

}  // namespace

CalibrationSettings calibration_settings_for(const Params& params) {
  CalibrationSettings st;
  const int side = static_cast<int>(std::ceil(2 * needed_half_side(st, params))) + 2;
  if (st.canvas_width < side || st.canvas_height < side) {
    st.canvas_width = std::max(st.canvas_width, side);
    st.canvas_height = std::max(st.canvas_height, side);
  }
  return st;
}

double interpolate_n_theta(const std::vector<double>& n_theta, double theta) {
  if (n_theta.empty()) throw TipVoterError("n_theta table is empty");
  const int n = static_cast<int>(n_theta.size());
  const double wrapped = std::remainder(theta, kPi);
  const double position = (wrapped + kPi / 2) / kPi * n - 0.5;
  const double base = std::floor(position);
  const double frac = position - base;
  const int k0 = ((static_cast<int>(base) % n) + n) % n, k1 = (k0 + 1) % n;
  return (1.0 - frac) * n_theta[k0] + frac * n_theta[k1];
}

std::vector<VotingEdge> half_plane_edges(cv::Size size, double theta, double offset) {
  theta = std::remainder(theta, kPi);
  const double c = std::cos(theta), s = std::sin(theta);
  const double px = (size.width - 1) / 2.0 - s * offset, py = (size.height - 1) / 2.0 + c * offset;
  std::vector<VotingEdge> edges;
  const bool shallow = std::abs(c) >= std::abs(s);
  const int steps = shallow ? size.width : size.height;
  for (int i = 0; i < steps; ++i) {
    // One edge pixel per column (row), the pixel nearest to the line, as a thin edge map has.
    const double x = shallow ? i : px + (i - py) * c / s;
    const double y = shallow ? py + (i - px) * s / c : i;
    const double xi = std::floor(x + 0.5), yi = std::floor(y + 0.5);
    if (xi < 0 || yi < 0 || xi >= size.width || yi >= size.height) continue;
    edges.push_back(VotingEdge{static_cast<float>(xi), static_cast<float>(yi), static_cast<float>(theta), 1.0f});
  }
  return edges;
}

std::vector<double> half_plane_response(TipVoter& voter, const CalibrationSettings& st, double theta,
                                        double offset) {
  const cv::Size size = voter.image_size();
  voter.accumulate(half_plane_edges(size, theta, offset));
  const double dx = std::cos(theta), dy = std::sin(theta), nx = -dy, ny = dx;
  const double cx = (size.width - 1) / 2.0 + nx * offset, cy = (size.height - 1) / 2.0 + ny * offset;
  const int samples = static_cast<int>(std::floor(st.half_length));
  std::vector<double> response(voter.plane_count(), 0.0);
  for (int s = 0; s < voter.plane_count(); ++s) {
    const cv::Mat1f plane = voter.plane(s);
    const double r = voter.radius(s), l = voter.bin_length(s);
    double sum = 0.0;
    for (int side = -1; side <= 1; side += 2)
      for (int t = -samples; t <= samples; ++t)
        sum += crest(plane, (cx + t * dx + side * r * nx) / l, (cy + t * dy + side * r * ny) / l);
    response[s] = sum / (2.0 * (2 * samples + 1));
  }
  return response;
}

Calibration calibrate(const Params& params, const CalibrationSettings& st) {
  validate(params);
  validate(st, params);
  TipVoter voter(params, cv::Size(st.canvas_width, st.canvas_height));
  const int planes = voter.plane_count(), n = st.orientations;
  std::vector<std::vector<double>> v(n, std::vector<double>(planes, 0.0));
  for (int j = 0; j < n; ++j) {
    const double theta = -kPi / 2 + (j + 0.5) * kPi / n;
    for (int k = 0; k < st.offsets; ++k) {
      const std::vector<double> r = half_plane_response(voter, st, theta, static_cast<double>(k) / st.offsets);
      for (int s = 0; s < planes; ++s) v[j][s] += r[s] / st.offsets;
    }
  }
  std::vector<double> plane_mean(planes, 0.0);
  for (int s = 0; s < planes; ++s) {
    for (int j = 0; j < n; ++j) plane_mean[s] += v[j][s] / n;
    if (!(plane_mean[s] > 0.0)) throw TipVoterError("calibration: plane " + std::to_string(s) + " got no votes");
  }
  Calibration cal{params, st, std::vector<double>(n), std::vector<double>(planes)};
  cal.params.c = planes;
  // n_theta first: the orientation profile relative to each plane's mean, averaged over planes.
  for (int j = 0; j < n; ++j) {
    double profile = 0.0;
    for (int s = 0; s < planes; ++s) profile += v[j][s] / plane_mean[s] / planes;
    cal.n_theta[j] = 1.0 / profile;
  }
  // Then n_s: a unit-weight straight edge's mean interest value becomes 1 on every plane.
  for (int s = 0; s < planes; ++s) {
    double mean = 0.0;
    for (int j = 0; j < n; ++j) mean += cal.n_theta[j] * v[j][s] / n;
    cal.n_s[s] = 1.0 / mean;
  }
  return cal;
}

}  // namespace tipflow::tip_voter
