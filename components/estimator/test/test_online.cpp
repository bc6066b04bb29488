#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"

#include <catch2/catch.hpp>

using namespace tipflow::estimator;
namespace syn = tipflow::estimator::synthetic;

TEST_CASE("online estimation converges to the batch answer", "[estimator][online]") {
    const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, 0.2, 81u);
    OnlineEstimator online(syn::camera(), {}, 10);
    std::vector<double> errors;
    for (std::size_t i = 0; i < obs.size(); ++i) {
        online.add(obs[i]);
        if (i < 4) CHECK_FALSE(online.current().has_value());
        if ((i + 1) % 50 == 0) {
            REQUIRE(online.current().has_value());
            errors.push_back((online.current()->tip_hand - syn::kTip).norm());
        }
    }
    const Estimate batch = estimate_tip(syn::camera(), obs);
    REQUIRE(online.current().has_value());
    CHECK((online.current()->tip_hand - batch.tip_hand).norm() < 2e-4);
    CHECK(online.current()->detections_total == 200);
    CHECK(errors.back() < 0.005);
    CHECK(online.size() == 200);
}

TEST_CASE("online estimator rejects a bad observation and reports why it has none", "[estimator][online]") {
    OnlineEstimator online(syn::camera(), {}, 1);
    Observation bad;
    bad.T_cam_hand.linear() *= 2.0;
    CHECK_THROWS_WITH(online.add(bad), Catch::Contains("observation 0"));
    const auto obs = syn::single_candidate_sequence(3, syn::kTip, 2.0, 0.0, 82u);
    for (const Observation& o : obs) online.add(o);
    CHECK_FALSE(online.current().has_value());
    CHECK_THAT(online.last_error(), Catch::Contains("at least 5"));
    CHECK_THROWS_AS(OnlineEstimator(syn::camera(), {}, 0), EstimatorError);
}
