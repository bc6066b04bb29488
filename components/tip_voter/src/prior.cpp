#include <tipflow/tip_voter/types.hpp>

#include <cmath>

namespace tipflow::tip_voter {

void validate(const SpatialPrior& prior, cv::Size image_size) {
  if (!std::isfinite(prior.u) || !std::isfinite(prior.v))
    throw TipVoterError("invalid SpatialPrior: centre (u, v) must be finite");
  if (!std::isfinite(prior.radius) || prior.radius < 0.0)
    throw TipVoterError("invalid SpatialPrior: radius must be >= 0 pixels");
  if (!std::isfinite(prior.sigma) || prior.sigma < 0.0)
    throw TipVoterError("invalid SpatialPrior: sigma must be >= 0 pixels");
  if (!prior.weight.empty() && prior.weight.size() != image_size)
    throw TipVoterError("invalid SpatialPrior: weight map is " + std::to_string(prior.weight.cols) + "x" +
                        std::to_string(prior.weight.rows) + ", image is " + std::to_string(image_size.width) +
                        "x" + std::to_string(image_size.height));
}

double prior_weight(const SpatialPrior& prior, double u, double v) {
  const double d2 = (u - prior.u) * (u - prior.u) + (v - prior.v) * (v - prior.v);
  double w = 1.0;
  if (prior.radius > 0.0 && d2 > prior.radius * prior.radius) return 0.0;
  if (prior.sigma > 0.0) w *= std::exp(-d2 / (2.0 * prior.sigma * prior.sigma));
  if (!prior.weight.empty()) {
    const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
    if (x < 0 || y < 0 || x >= prior.weight.cols || y >= prior.weight.rows) return 0.0;
    w *= prior.weight(y, x);
  }
  return w;
}

}  // namespace tipflow::tip_voter
