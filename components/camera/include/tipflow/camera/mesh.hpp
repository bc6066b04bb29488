#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace tipflow::camera {

// Surface appearance: a texture modulated by ambient + Lambertian shading,
// plus a white Blinn-Phong highlight for glossy plastics and metals.
struct Material {
  cv::Mat texture;          // CV_8UC3, rows follow v (row 0 = v 1), cols follow u
  float ambient = 0.35f;
  float diffuse = 0.65f;
  float specular = 0.0f;    // highlight strength, 0..1 of full white
  float shininess = 20.0f;  // Blinn-Phong exponent
};

struct Vertex {
  Eigen::Vector3f p;   // position in the part's frame, metres
  Eigen::Vector3f n;   // unit normal
  Eigen::Vector2f uv;  // texture coordinates, u wraps, v in [0, 1]
};

// Which rigid body a mesh moves with.
enum class Body { hand, forearm };

// One triangulated piece of a tool or of the robot's arm.
struct MeshPart {
  std::vector<Vertex> vertices;
  std::vector<std::array<int, 3>> triangles;
  Material material;
  Body body = Body::hand;
  bool is_tool = true;  // false for the fist and forearm (the occluders of the tip)
};

}  // namespace tipflow::camera
