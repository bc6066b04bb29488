// Reading body volumes from a robot file for the prior (eq 2).
#include <catch2/catch.hpp>

#include <fstream>

#include "graph_run.hpp"
#include "tipflow/estimator/robot_body.hpp"

using namespace tipflow::estimator;

TEST_CASE("read_robot_body: domo's hand volumes are read, world ones skipped by name") {
  const RobotBody body = read_robot_body(std::string(TIPFLOW_SOURCE_DIR) + "/hal/robots/domo.yaml");
  REQUIRE(body.hand.size() == 2);
  CHECK(body.hand[0].shape == BodyVolume::Shape::Box);
  CHECK(body.hand[0].half_extents.isApprox(Eigen::Vector3d::Constant(0.045)));
  CHECK(body.hand[1].shape == BodyVolume::Shape::Capsule);
  CHECK(body.hand[1].b.isApprox(Eigen::Vector3d(-0.31, 0, 0)));
  CHECK(body.hand[1].radius == 0.05);  // encloses the rendered sleeve (46 mm)
  CHECK(body.skipped == std::vector<std::string>{"torso", "head"});
}

TEST_CASE("read_robot_body: mistakes name the file and the key") {
  const auto dir = tipflow::component_test::temp_dir("robot_body");
  const auto write = [&](const std::string& text) {
    std::ofstream(dir / "robot.yaml") << text;
    return dir / "robot.yaml";
  };
  CHECK(read_robot_body(write("camera: {}\n")).hand.empty());
  CHECK_THROWS_WITH(read_robot_body(write("body:\n  - {shape: sphere, center: [0, 0], radius: 1}\n")),
                    Catch::Contains("robot.yaml: key 'body[0].center': must be a list of 3 numbers"));
  CHECK_THROWS_WITH(read_robot_body(write("body:\n  - {shape: cone}\n")), Catch::Contains("key 'body[0].shape'"));
  CHECK_THROWS_WITH(read_robot_body(write("body:\n  - {shape: capsule, a: [0,0,0], b: [1,0,0], radius: -1}\n")),
                    Catch::Contains("'body[0].radius': must be positive"));
  CHECK_THROWS_WITH(read_robot_body(dir / "missing.yaml"), Catch::Contains("missing.yaml: cannot read"));
}
