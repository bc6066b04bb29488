#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <vector>

namespace tipflow::estimator {

// Every invalid input or unanswerable question (too few detections, too little
// viewpoint change) is reported with this type and a message naming the cause.
class EstimatorError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A point counts as in front of the camera only this far along its optical
// axis [m]: the estimator's default, and the least depth at which the tool-end
// and rim fits project a point.
inline constexpr double kMinViewDepth = 0.02;

// Pinhole camera, distortion already removed (shared convention: OpenCV axes).
struct Camera {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    int width = 0;
    int height = 0;
};

// One 2D tip candidate d_i of a frame, in pixels.
struct Candidate {
    double u = 0.0;
    double v = 0.0;
    double scale = -1.0;  // detected tip radius in pixels, < 0 when unknown
    double score = 0.0;   // the detector's own response
};

// One frame: the kinematic configuration c_i (as the hand-to-camera transform)
// and the detector's candidates, best first (may be empty).
struct Observation {
    Eigen::Isometry3d T_cam_hand = Eigen::Isometry3d::Identity();
    std::vector<Candidate> candidates;
};

// A simple volume of the robot's body in {H}, where the prior is ~zero.
struct BodyVolume {
    enum class Shape { Sphere, Capsule, Box };
    Shape shape = Shape::Sphere;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // sphere/box centre, capsule end 1
    Eigen::Vector3d b = Eigen::Vector3d::Zero();  // capsule end 2
    double radius = 0.0;                          // sphere, capsule [m]
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();       // box [m]
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();       // box axes in {H}

    static BodyVolume sphere(const Eigen::Vector3d& centre, double radius);
    static BodyVolume capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius);
    static BodyVolume box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extents,
                          const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());
};

// "Clearly more distal" (the paper's §3 assumption with a tolerance): about
// two broad tips' radii, which keeps the voter's estimate of a broad tip
// against edge-max's rim points, and optima a few millimetres apart from
// being told apart by distance alone (Config::distal_margin).
constexpr double kDistalMargin = 0.03;  // [m]
// Of the frames: an optimum that projects well inside the image in fewer is
// not the tip the robot watched (see Alternative::in_view).
constexpr double kMinInView = 0.9;

// Parameters of the model (eq 1), the prior (eq 2) and the search.
struct Config {
    double sigma_t_px = 3.0;           // detection noise of N_t [px]
    double sigma_f_px = -1.0;          // spread of N_f [px]; < 0: max(width, height) / 2
    double false_detection_prob = 0.3; // the mixing parameter m
    double rank_prior_ratio = 0.5;     // P(tip is candidate k) ~ ratio^k, k = 0 best
    int max_candidates_per_frame = 5;  // later candidates are ignored

    double max_distance_from_hand = 1.0;   // prior support radius [m]
    std::vector<BodyVolume> body;          // prior ~zero inside these [m, {H}]
    double min_depth = kMinViewDepth;      // in front of the camera when z > this [m]
    double max_behind_fraction = 0.1;      // more frames than this behind: implausible

    int ransac_iterations = 200;
    unsigned ransac_seed = 20060515u;
    double min_pair_angle = 0.03;          // triangulation angle of a hypothesis [rad]
    int max_starts = 4;                    // Nelder-Mead starts (distinct seeds)
    double seed_separation = 0.02;         // distinct seeds are this far apart [m]
    double nm_initial_step = 0.003;        // [m]
    double nm_xtol = 1e-5;                 // [m]
    int nm_max_evaluations = 600;

    int min_detections = 5;                // frames with detections needed
    double min_viewpoint_change = 0.1;     // largest ray angle among inliers [rad]
    double merge_radius = 0.005;           // optima closer than this are one [m]
    double min_support_fraction = 0.2;     // well supported: share of detections...
    double support_ratio = 0.5;            // ...and share of the best optimum's support
    double distal_margin = kDistalMargin;  // optima this close in distance from the hand [m]...
    double distal_posterior_ratio = 0.75;  // ...are out of the distal race below this share of the other's posterior
    double shared_detections = 0.7;        // out of it too with this share of its detections explained alike by a better-supported optimum (> 1: off)
    double boundary_margin = 0.003;        // optimum this close to the prior edge [m]
    double hessian_step = 1e-4;            // finite-difference step [m]
};

// A distinct optimum of eq 2 found by the multi-start search.
struct Alternative {
    Eigen::Vector3d tip_hand = Eigen::Vector3d::Zero();
    double log_posterior = 0.0;   // up to a constant
    int support = 0;              // frames whose detection it explains
    double distance_from_hand = 0.0;
    double in_view = 1.0;         // fraction of frames it projects well inside the image
    bool well_supported = false;
    bool outweighed = false;      // a far more probable optimum lies within distal_margin of its distance
    bool shadowed = false;        // a better-supported optimum explains most of its detections by the same candidates
    bool chosen = false;
};

struct Estimate {
    Eigen::Vector3d tip_hand = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // [m^2]
    std::vector<int> inlier_frames;       // indices into the observation list
    std::vector<int> chosen_candidate;    // per observation, -1 = none is the tip
    int detections_used = 0;              // inlier frames
    int detections_total = 0;             // frames with at least one candidate
    double reprojection_rms_px = 0.0;     // over the inliers
    double tip_radius = -1.0;             // [m] from inlier scales, < 0 unknown
    double in_view = 1.0;                 // fraction of frames it projects well inside the image
    bool on_prior_boundary = false;
    std::vector<std::string> warnings;
    std::vector<Alternative> alternatives;
};

}  // namespace tipflow::estimator
