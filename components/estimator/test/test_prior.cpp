#include "tipflow/estimator/estimator.hpp"

#include "prior.hpp"

#include <catch2/catch.hpp>

using namespace tipflow::estimator;
using tipflow::estimator::detail::signed_distance;

TEST_CASE("body volumes have signed distances", "[estimator][prior]") {
    const BodyVolume s = BodyVolume::sphere({0, 0, 0.1}, 0.05);
    CHECK(signed_distance(s, {0, 0, 0.1}) == Approx(-0.05));
    CHECK(signed_distance(s, {0, 0.2, 0.1}) == Approx(0.15));

    const BodyVolume c = BodyVolume::capsule({-0.06, 0, 0}, {-0.31, 0, 0}, 0.04);
    CHECK(signed_distance(c, {-0.2, 0.0, 0.0}) == Approx(-0.04));
    CHECK(signed_distance(c, {-0.2, 0.1, 0.0}) == Approx(0.06));
    CHECK(signed_distance(c, {0.0, 0.0, 0.0}) == Approx(0.02));

    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const BodyVolume b = BodyVolume::box({0, 0, 0}, {0.1, 0.02, 0.03}, Rz);
    CHECK(signed_distance(b, {0, 0, 0}) == Approx(-0.02));
    CHECK(signed_distance(b, Rz * Eigen::Vector3d(0.15, 0, 0)) == Approx(0.05));
    CHECK(signed_distance(b, Eigen::Vector3d(0.15, 0, 0)) > 0.0);

    detail::PriorRegion region;
    const std::vector<BodyVolume> body{s};
    region.body = &body;
    region.max_distance = 1.0;
    CHECK(region.penetration({0, 0, 0.1}) == Approx(0.05));
    CHECK(region.penetration({0, 0, 1.5}) == Approx(0.5));
    CHECK(region.penetration({0, 0.5, 0}) == 0.0);
    CHECK(region.distance_to_boundary({0, 0.5, 0}) == Approx(std::sqrt(0.26) - 0.05));  // nearer the sphere than the 1 m edge
}

TEST_CASE("bad body volumes are rejected", "[estimator][prior]") {
    Camera cam;
    cam.width = 640;
    cam.height = 480;
    cam.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
    Config cfg;
    cfg.body = {BodyVolume::sphere({0, 0, 0}, 0.04), BodyVolume::sphere({0, 0, 0}, -1.0)};
    CHECK_THROWS_WITH(validate(cam, cfg), Catch::Contains("body[1]"));
    cfg.body = {BodyVolume::box({0, 0, 0}, {0.1, 0.1, 0.1}, 2.0 * Eigen::Matrix3d::Identity())};
    CHECK_THROWS_WITH(validate(cam, cfg), Catch::Contains("orthonormal"));
    CHECK_NOTHROW(validate(cam, Config{}));
}
