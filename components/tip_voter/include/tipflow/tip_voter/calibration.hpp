#pragma once

#include <tipflow/tip_voter/params.hpp>
#include <tipflow/tip_voter/types.hpp>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace tipflow::tip_voter {

class TipVoter;

// How the rotating half-plane of section 4.1 is synthesised and measured.
struct CalibrationSettings {
  int orientations = 90;      // n_theta table bins over [-pi/2, pi/2), one half-plane each
  int offsets = 4;            // sub-pixel shifts of the boundary, k / offsets pixels
  int canvas_width = 640;     // synthetic image, pixels
  int canvas_height = 480;
  double half_length = 120.0; // interest values are sampled within this distance of the centre, px
};

// The normalisation functions of eq 9 and the parameters they were made for.
// n_theta[k] belongs to orientation -pi/2 + (k + 0.5) pi / N and is interpolated
// linearly (periodically, theta ~ theta + pi) in between; n_s[s - 1] is the plane factor.
struct Calibration {
  Params params;
  CalibrationSettings settings;
  std::vector<double> n_theta;
  std::vector<double> n_s;
};

// n_theta interpolated at theta (any real angle; wrapped modulo pi).
double interpolate_n_theta(const std::vector<double>& n_theta, double theta);

// The unit-weight edges of a straight half-plane boundary through the image centre
// shifted by `offset` pixels along its normal, rasterised one edge pixel per column
// (or per row for steep lines) as an edge detector would; theta = the line direction.
std::vector<VotingEdge> half_plane_edges(cv::Size size, double theta, double offset);

// The interest-point value of every plane for one half-plane (vector index s - 1):
// the half-plane makes a ridge in plane s along each of the two lines at distance r_s
// from its boundary. We sample both ridges every pixel within settings.half_length of
// the centre, take at each sample the largest bin of the 3x3 bins around it (the ridge
// crest) and average those crest values. The voter must have been built for the canvas.
std::vector<double> half_plane_response(TipVoter& voter, const CalibrationSettings& settings,
                                        double theta, double offset);

// Section 4.1: first n_theta so that the planes' mean response is flat over orientation,
// then n_s so that every plane's mean response is 1 (the value of a unit-weight edge).
Calibration calibrate(const Params& params, const CalibrationSettings& settings = {});

// The default settings, with the canvas enlarged (square) where r_max needs more room
// than 640x480, as the re-detection of a large image's broad tips does.
CalibrationSettings calibration_settings_for(const Params& params);

// YAML (yaml-cpp) round trip. load_calibration throws TipVoterError on a missing or
// malformed file; the second form also throws if the file was made for other Params.
void write_calibration(const std::string& path, const Calibration& calibration);
Calibration load_calibration(const std::string& path);
Calibration load_calibration(const std::string& path, const Params& expected);

// components/tip_voter/data/default_calibration.yaml in the source tree, made for Params{}.
std::string default_calibration_file();

}  // namespace tipflow::tip_voter
