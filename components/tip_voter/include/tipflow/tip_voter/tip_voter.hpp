#pragma once

#include <tipflow/tip_voter/calibration.hpp>
#include <tipflow/tip_voter/params.hpp>
#include <tipflow/tip_voter/types.hpp>

#include <opencv2/core.hpp>

#include <span>
#include <vector>

namespace tipflow::tip_voter {

// The multi-scale tip detector of section 4. Holds the scale-space planes and every
// scratch buffer, so detect() allocates nothing once the object exists. Not thread-safe.
class TipVoter {
 public:
  // Uncalibrated: n_theta = n_s = 1 (the raw detector of Figure 4).
  TipVoter(const Params& params, cv::Size image_size);
  // Calibrated; throws TipVoterError if the calibration was made for other Params.
  TipVoter(const Params& params, cv::Size image_size, const Calibration& calibration);

  // Votes (eqs 6, 7, 9), blurs (eq 8), applies the optional prior and returns the
  // top_k scale-space maxima after non-maximum suppression, best first. The first is the
  // strongest response over all planes, the paper's tip. Edges with non-finite fields
  // or negative weight throw TipVoterError. A different image_size re-allocates.
  const std::vector<Candidate>& detect(std::span<const VotingEdge> edges,
                                       const SpatialPrior* prior = nullptr);
  const std::vector<Candidate>& detect(std::span<const VotingEdge> edges, cv::Size image_size,
                                       const SpatialPrior* prior = nullptr);

  // The two halves of detect(), for inspection and calibration.
  void accumulate(std::span<const VotingEdge> edges);
  const std::vector<Candidate>& find_candidates(const SpatialPrior* prior = nullptr);

  void set_calibration(const Calibration& calibration);
  void set_image_size(cv::Size image_size);

  const Params& params() const { return params_; }
  cv::Size image_size() const { return image_size_; }
  int plane_count() const { return static_cast<int>(radii_.size()); }
  double radius(int plane) const { return radii_.at(plane); }
  int bin_length(int plane) const { return bin_lengths_.at(plane); }
  const std::vector<double>& n_s() const { return n_s_; }

  // A view of a plane's blurred, normalised response (and prior weight, if one was
  // given), valid until the next frame; element (by, bx) is the bin centred on image
  // pixel (bx l_s, by l_s).
  cv::Mat1f plane(int plane) const;
  // Response at image position (u, v) in a plane, bilinear between bin centres.
  double sample(int plane, double u, double v) const;

  // Figure 4: a mosaic of the planes (smallest scale top-left, row-major), each tile the
  // image size halved, 8-bit, normalised per plane or by the global maximum.
  cv::Mat render_planes(bool per_plane_normalisation = true) const;

 private:
  struct Region { int x0 = 0, y0 = 0, x1 = -1, y1 = -1; };  // inclusive bin box; empty if x1 < x0

  void configure();
  void build_angle_table(const std::vector<double>& n_theta);
  void prepare_edges(std::span<const VotingEdge> edges);
  void vote_plane(int s);
  void blur_plane(int s);
  void apply_prior(int s, const SpatialPrior& prior);
  void collect_maxima(int s, float threshold);
  bool is_scale_maximum(int s, int bx, int by, float value) const;
  float neighbourhood_max(int s, double u, double v) const;
  void refine(Candidate& c) const;
  void suppress_non_maxima();
  cv::Mat1f inner(const cv::Mat1f& padded, int s) const;

  Params params_;
  cv::Size image_size_;
  std::vector<double> radii_;
  std::vector<int> bin_lengths_;
  std::vector<double> n_s_;
  std::vector<float> kernel_;
  std::vector<cv::Size> plane_sizes_;

  static constexpr int kAngleBins = 4096;
  std::vector<float> angle_nx_, angle_ny_, angle_n_theta_;

  std::vector<cv::Mat1f> votes_;    // m_s of eq 7, one zero bin of padding on every side
  std::vector<cv::Mat1f> blurred_;  // G * m_s of eq 8 times n_s
  std::vector<Region> dirty_;       // bins touched by this frame's votes, per plane
  std::vector<Region> active_;      // bins of blurred_ that may be non-zero, per plane

  // An edge ready to vote: position, unit normal of eq 6 and weight n_theta w_i.
  struct PreparedEdge {
    float x, y, nx, ny, w;
  };
  std::vector<PreparedEdge> staged_, edges_;  // edges_ is staged_ ordered by image band
  std::vector<int> band_of_, band_start_;
  std::vector<float> prior_gx_, prior_dx2_;  // per-column Gaussian factor and squared distance
  std::vector<Candidate> maxima_;
  std::vector<Candidate> candidates_;
};

}  // namespace tipflow::tip_voter
