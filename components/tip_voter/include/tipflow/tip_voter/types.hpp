#pragma once

#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>

namespace tipflow::tip_voter {

// Every error of this package: bad parameters, bad input, bad calibration files.
class TipVoterError : public std::runtime_error {
 public:
  explicit TipVoterError(const std::string& what) : std::runtime_error("tip_voter: " + what) {}
};

// One weighted edge e_i of paper section 4: image position x_i (pixels), direction
// along the edge theta_i (radians, [-pi/2, pi/2]; other values are wrapped modulo pi)
// and motion weight w_i >= 0.
struct VotingEdge {
  float x = 0.0f;
  float y = 0.0f;
  float theta = 0.0f;
  float weight = 0.0f;
};

// A detected interest point: image position (pixels), tip radius r_s (pixels; < 0 when
// the detector has no scale), response value and 0-based plane index (s - 1; -1 if none).
struct Candidate {
  double u = 0.0;
  double v = 0.0;
  double scale = -1.0;
  double score = 0.0;
  int plane = -1;
};

// Optional spatial prior for estimate-guided re-detection: scores are multiplied by
// the product of every enabled factor, evaluated at the candidate's image position.
struct SpatialPrior {
  double u = 0.0;       // predicted tip position, pixels
  double v = 0.0;
  double radius = 0.0;  // > 0: hard region of interest, weight 0 farther than this (pixels)
  double sigma = 0.0;   // > 0: Gaussian weight exp(-d^2 / (2 sigma^2)), d in pixels
  cv::Mat1f weight;     // optional per-pixel weight map of the image's size; empty = none
};

// Throws TipVoterError if the prior has non-finite or negative fields, or a weight map
// whose size is not image_size.
void validate(const SpatialPrior& prior, cv::Size image_size);

// The prior's weight at image position (u, v), the product of its enabled factors.
double prior_weight(const SpatialPrior& prior, double u, double v);

}  // namespace tipflow::tip_voter
