#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <limits>

using namespace tipflow::estimator;
namespace syn = tipflow::estimator::synthetic;

TEST_CASE("tip within 5 mm with 20% uniform outliers", "[estimator]") {
    for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
        const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.2, seed);
        const Estimate e = estimate_tip(syn::camera(), obs);
        INFO("seed " << seed << " estimate " << e.tip_hand.transpose());
        CHECK((e.tip_hand - syn::kTip).norm() < 0.005);
        CHECK(e.detections_total == 200);
        CHECK(e.detections_used > 140);
        CHECK(e.detections_used < 175);
        CHECK(e.reprojection_rms_px > 2.0);
        CHECK(e.reprojection_rms_px < 3.7);
        CHECK_FALSE(e.on_prior_boundary);
    }
}

TEST_CASE("still converges with 40% outliers", "[estimator]") {
    for (unsigned seed : {11u, 12u, 13u}) {
        const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.4, seed);
        const Estimate e = estimate_tip(syn::camera(), obs);
        INFO("seed " << seed << " estimate " << e.tip_hand.transpose());
        CHECK((e.tip_hand - syn::kTip).norm() < 0.010);
    }
}

TEST_CASE("inliers are the true detections", "[estimator]") {
    std::vector<bool> outlier;
    const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.25, 7u, &outlier);
    const Estimate e = estimate_tip(syn::camera(), obs);
    REQUIRE(e.chosen_candidate.size() == obs.size());
    int mismatches = 0;
    for (std::size_t i = 0; i < obs.size(); ++i) {
        const double miss = (predict(syn::camera(), obs[i].T_cam_hand, syn::kTip) -
                             Eigen::Vector2d(obs[i].candidates[0].u, obs[i].candidates[0].v)).norm();
        if (!outlier[i]) {
            CHECK(e.chosen_candidate[i] == 0);
        } else if (e.chosen_candidate[i] == 0) {
            // An outlier that fell on the tip's projection is indistinguishable from it.
            CHECK(miss < 15.0);
            ++mismatches;
        }
    }
    CHECK(mismatches <= 2);
    CHECK(static_cast<int>(e.inlier_frames.size()) == e.detections_used);
    for (int f : e.inlier_frames) CHECK(e.chosen_candidate[f] == 0);
}

TEST_CASE("covariance is positive definite and shrinks with more data", "[estimator]") {
    const auto many = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.2, 21u);
    const std::vector<Observation> few(many.begin(), many.begin() + 30);
    const Estimate e_few = estimate_tip(syn::camera(), few);
    const Estimate e_many = estimate_tip(syn::camera(), many);
    for (const Estimate* e : {&e_few, &e_many}) {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e->covariance);
        CHECK(eig.eigenvalues().minCoeff() > 0.0);
        CHECK((e->covariance - e->covariance.transpose()).norm() < 1e-12);
        // The error is plausible under the reported covariance.
        const Eigen::Vector3d d = e->tip_hand - syn::kTip;
        CHECK(d.dot(e->covariance.inverse() * d) < 25.0);
    }
    CHECK(e_many.covariance.trace() < 0.5 * e_few.covariance.trace());
    CHECK(e_many.covariance.trace() < 1e-5);  // a few mm standard deviation at most
}

TEST_CASE("too few detections is an error, never an estimate", "[estimator]") {
    auto obs = syn::single_candidate_sequence(4, syn::kTip, 2.0, 0.0, 31u);
    CHECK_THROWS_AS(estimate_tip(syn::camera(), obs), EstimatorError);
    CHECK_THROWS_WITH(estimate_tip(syn::camera(), obs), Catch::Contains("at least 5"));

    auto empty = syn::single_candidate_sequence(50, syn::kTip, 2.0, 0.0, 32u);
    for (std::size_t i = 3; i < empty.size(); ++i) empty[i].candidates.clear();
    CHECK_THROWS_AS(estimate_tip(syn::camera(), empty), EstimatorError);

    // One and the same view repeated: no viewpoint change at all.
    auto still = syn::single_candidate_sequence(1, syn::kTip, 0.0, 0.0, 33u);
    std::vector<Observation> repeated(40, still.front());
    CHECK_THROWS_WITH(estimate_tip(syn::camera(), repeated), Catch::Contains("viewpoint"));
}

TEST_CASE("bad input is rejected with a message naming it", "[estimator]") {
    auto obs = syn::single_candidate_sequence(20, syn::kTip, 2.0, 0.0, 41u);
    obs[7].T_cam_hand.linear() *= 1.1;
    CHECK_THROWS_WITH(estimate_tip(syn::camera(), obs), Catch::Contains("observation 7"));

    obs = syn::single_candidate_sequence(20, syn::kTip, 2.0, 0.0, 41u);
    obs[3].candidates[0].u = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(estimate_tip(syn::camera(), obs), Catch::Contains("observation 3"));

    Config bad;
    bad.false_detection_prob = 1.0;
    CHECK_THROWS_WITH(estimate_tip(syn::camera(), obs, bad), Catch::Contains("false_detection_prob"));
    Camera cam = syn::camera();
    cam.width = 0;
    CHECK_THROWS_WITH(estimate_tip(cam, obs), Catch::Contains("width"));
}

TEST_CASE("predict and mean prediction error", "[estimator]") {
    const Camera cam = syn::camera();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.1, -0.05, 0.5);
    const Eigen::Vector2d px = predict(cam, T, Eigen::Vector3d(0.0, 0.0, 0.0));
    CHECK(px.x() == Approx(525 * 0.2 + 319.5));
    CHECK(px.y() == Approx(-525 * 0.1 + 239.5));
    CHECK_THROWS_AS(predict(cam, T, Eigen::Vector3d(0, 0, -0.6)), EstimatorError);

    const std::vector<Eigen::Isometry3d> poses{T, T};
    const std::vector<Eigen::Vector2d> labels{px + Eigen::Vector2d(3, 4), px};
    CHECK(mean_prediction_error(cam, poses, labels, Eigen::Vector3d::Zero()) == Approx(2.5));
    CHECK_THROWS_AS(mean_prediction_error(cam, poses, {px}, Eigen::Vector3d::Zero()), EstimatorError);
}
