#include <tipflow/tip_voter/params.hpp>
#include <tipflow/tip_voter/types.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace tipflow::tip_voter {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw TipVoterError("invalid Params: " + message);
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

}  // namespace

void validate(const Params& p) {
  require(std::isfinite(p.r_min) && p.r_min > 0.0, "r_min must be a positive number of pixels");
  require(std::isfinite(p.r_max) && p.r_max > p.r_min, "r_max must be larger than r_min");
  require(p.c == 0 || p.c >= 2, "c must be 0 (derive from ratio) or at least 2 planes");
  require(p.c != 0 || (std::isfinite(p.ratio) && p.ratio > 1.0), "ratio must be > 1 when c == 0");
  require(std::isfinite(p.beta) && p.beta > 0.0, "beta must be positive");
  require(std::isfinite(p.blur_sigma) && p.blur_sigma >= 0.0, "blur_sigma must be >= 0 bins");
  require(std::isfinite(p.blur_truncation) && p.blur_truncation > 0.0, "blur_truncation must be positive");
  require(p.top_k >= 1, "top_k must be at least 1");
  require(std::isfinite(p.nms_radius) && p.nms_radius >= 0.0, "nms_radius must be >= 0 pixels");
  require(std::isfinite(p.min_score), "min_score must be finite");
  if (p.c == 0) {
    const double c = std::round(std::log(p.r_max / p.r_min) / std::log(p.ratio) + 1.0);
    require(c >= 2.0 && c <= 1000.0, "ratio gives " + std::to_string(c) + " planes (eq 5); need 2..1000");
  }
  require(p.c <= 1000, "c must be at most 1000 planes");
}

int plane_count(const Params& p) {
  validate(p);
  if (p.c != 0) return p.c;
  // Eq 5: c = round(log_{r_{s+1}/r_s}(r_max / r_min) + 1).
  return static_cast<int>(std::round(std::log(p.r_max / p.r_min) / std::log(p.ratio) + 1.0));
}

double scale_ratio(const Params& p) {
  // Eq 4.
  return std::exp((std::log(p.r_max) - std::log(p.r_min)) / (plane_count(p) - 1));
}

double scale_radius(const Params& p, double s) {
  // Eq 3.
  const double c = plane_count(p);
  return std::exp((std::log(p.r_max) - std::log(p.r_min)) / (c - 1.0) * (s - 1.0) + std::log(p.r_min));
}

int bin_length(const Params& p, int s) {
  const double width = scale_radius(p, s + 0.5) - scale_radius(p, s - 0.5);
  // The small epsilon keeps ratios that give an exact integer from rounding up by noise.
  return std::max(1, static_cast<int>(std::ceil(p.beta * width - 1e-9)));
}

std::vector<double> scale_radii(const Params& p) {
  std::vector<double> r(plane_count(p));
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = scale_radius(p, static_cast<double>(i + 1));
  return r;
}

std::vector<int> bin_lengths(const Params& p) {
  std::vector<int> l(plane_count(p));
  for (std::size_t i = 0; i < l.size(); ++i) l[i] = bin_length(p, static_cast<int>(i + 1));
  return l;
}

bool same_voting_geometry(const Params& a, const Params& b) {
  return plane_count(a) == plane_count(b) && close(a.r_min, b.r_min) && close(a.r_max, b.r_max) &&
         close(a.beta, b.beta) && close(a.blur_sigma, b.blur_sigma) &&
         close(a.blur_truncation, b.blur_truncation);
}

}  // namespace tipflow::tip_voter
