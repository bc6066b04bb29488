#pragma once

#include <vector>

namespace tipflow::tip_voter {

// Parameters of the multi-scale interest point detector (paper section 4).
// Scales are indexed s = 1..c as in the paper; APIs taking a plane index use s - 1.
struct Params {
  double r_min = 3.0;            // smallest tip radius r_1, pixels
  double r_max = 40.0;           // largest tip radius r_c, pixels
  int c = 0;                     // number of planes; 0 = derive from `ratio` by eq 5
  double ratio = 1.3;            // desired r_{s+1}/r_s, used only when c == 0
  double beta = 1.0;             // bin length factor of l_s = ceil(beta (r_{s+.5} - r_{s-.5}))
  double blur_sigma = 1.0;       // Gaussian low-pass of eq 8, in bins; 0 = no blur
  double blur_truncation = 2.0;  // FIR half-width = ceil(blur_truncation * blur_sigma) bins
  int top_k = 5;                 // number of candidates reported, best first
  double nms_radius = 10.0;      // candidates closer than this to a better one are dropped, px
  double min_score = 0.0;        // candidates must score strictly above this
  bool refine = false;           // quadratic sub-bin refinement in x, y and log-scale
};

// Throws TipVoterError naming the first invalid field.
void validate(const Params& p);

// c: p.c if set, else eq 5 from p.ratio. At least 2.
int plane_count(const Params& p);

// Eq 4: the constant ratio r_{s+1}/r_s.
double scale_ratio(const Params& p);

// Eq 3 evaluated at real-valued s (s = 1..c gives the planes, s +- 0.5 the bin edges).
double scale_radius(const Params& p, double s);

// l_s = ceil(beta (r_{s+0.5} - r_{s-0.5})), at least 1 pixel.
int bin_length(const Params& p, int s);

// r_s and l_s for s = 1..c (vector index s - 1).
std::vector<double> scale_radii(const Params& p);
std::vector<int> bin_lengths(const Params& p);

// True if a calibration made for `a` is valid for `b`: same planes, bins and blur.
bool same_voting_geometry(const Params& a, const Params& b);

}  // namespace tipflow::tip_voter
