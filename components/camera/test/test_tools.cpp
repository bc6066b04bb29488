#include <catch2/catch.hpp>

#include <algorithm>

#include "tipflow/camera/errors.hpp"
#include "tipflow/camera/tools.hpp"

using namespace tipflow::camera;

TEST_CASE("the registry holds the five tools and names the known ones on a bad name", "[tools]") {
  const std::vector<std::string> names = tool_names();
  for (const char* n : {"bottle", "brush", "cup", "marker", "screwdriver"})
    CHECK(std::find(names.begin(), names.end(), n) != names.end());
  try {
    tool("hammer");
    FAIL("no error for an unknown tool");
  } catch (const RenderError& e) {
    CHECK_THAT(e.what(), Catch::Contains("hammer") && Catch::Contains("screwdriver"));
  }
}

TEST_CASE("each tool's tip is its most distal point along +z_H, on the tool axis", "[tools]") {
  for (const std::string& name : tool_names()) {
    INFO(name);
    const ToolModel& t = tool(name);
    double top = -1;
    for (const MeshPart& p : t.parts)
      for (const Vertex& v : p.vertices) top = std::max(top, double(v.p.z()));
    CHECK(t.tip_hand.z() == Approx(top).margin(1e-6));
    CHECK(t.tip_hand.head<2>().norm() < 1e-9);
    CHECK(t.tip_hand.z() > 0.12);
    CHECK(t.tip_hand.z() < 0.35);
  }
}

TEST_CASE("tip radii match the tools' ends", "[tools]") {
  CHECK(tool("bottle").tip_radius >= 0.012);
  CHECK(tool("bottle").tip_radius <= 0.015);
  CHECK(tool("cup").tip_radius == Approx(0.04).margin(0.002));
  CHECK(tool("brush").tip_radius == Approx(0.012).margin(0.001));
  CHECK(tool("screwdriver").tip_radius == Approx(0.003).margin(0.0005));
  // The tip disc is as wide as the tool right at its end (rim, blade edge).
  for (const char* name : {"bottle", "cup", "screwdriver"}) {
    INFO(name);
    const ToolModel& t = tool(name);
    double r = 0;
    for (const MeshPart& p : t.parts)
      for (const Vertex& v : p.vertices)
        if (v.p.z() > t.tip_hand.z() - 0.002) r = std::max(r, double(v.p.head<2>().norm()));
    CHECK(r == Approx(t.tip_radius).margin(0.001));
  }
}

TEST_CASE("meshes are well formed: valid indices, unit normals, colour textures", "[tools]") {
  std::vector<const MeshPart*> parts;
  for (const std::string& name : tool_names())
    for (const MeshPart& p : tool(name).parts) parts.push_back(&p);
  for (const MeshPart& p : arm_parts()) parts.push_back(&p);
  for (const MeshPart& p : arm_parts(HandStyle::gripper)) parts.push_back(&p);
  for (const MeshPart* p : parts) {
    REQUIRE(!p->triangles.empty());
    for (const auto& tri : p->triangles)
      for (int i : tri) REQUIRE((i >= 0 && i < int(p->vertices.size())));
    for (const Vertex& v : p->vertices) REQUIRE(v.n.norm() == Approx(1.0f).margin(1e-4));
    REQUIRE(p->material.texture.type() == CV_8UC3);
    REQUIRE(!p->material.texture.empty());
  }
}

TEST_CASE("the fist surrounds the palm and the forearm runs along -x from the wrist", "[tools]") {
  bool fist = false, forearm = false;
  for (const MeshPart& p : arm_parts()) {
    CHECK_FALSE(p.is_tool);
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
    for (const Vertex& v : p.vertices) lo = lo.cwiseMin(v.p), hi = hi.cwiseMax(v.p);
    if (p.body == Body::hand && lo.x() < -0.04f && hi.x() > 0.04f && lo.z() < -0.04f && hi.z() > 0.04f) fist = true;
    if (p.body == Body::forearm && lo.x() < -0.24f && hi.x() < 0.05f) forearm = true;
  }
  CHECK(fist);
  CHECK(forearm);
}
