#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "tipflow/camera/mesh.hpp"

namespace tipflow::camera::detail {

struct Intrinsics {
  float fx, fy, cx, cy;
  int width, height;
};

// A z-buffered triangle rasteriser with Gouraud-shaded, perspective-correct
// textured triangles, drawn at `supersample` x `supersample` samples per pixel
// inside the bounding box of the drawn meshes only, then averaged over the
// image (coverage anti-aliasing). Hand-written: OpenCV has no z-buffered
// textured triangle rasterisation and a GPU context is not available.
class Rasterizer {
public:
  Rasterizer(const Intrinsics& camera, int supersample, const Eigen::Vector3d& light_dir, double near_plane);

  // Starts a frame: forgets the meshes of the last one.
  void clear();
  // Transforms, shades and projects a mesh; it is drawn by rasterise().
  void add(const MeshPart& part, const Eigen::Isometry3d& T_cam_part);
  void rasterise();
  // Blends the drawn meshes over `bgr` (CV_8UC3, camera size).
  void composite(cv::Mat& bgr) const;
  // True if a non-tool surface (fist or forearm) was drawn at pixel (u, v)
  // nearer to the camera than depth z.
  bool body_in_front(double u, double v, double z) const;

private:
  struct ScreenVertex {
    Eigen::Vector3f p, n;   // camera frame
    float x, y, iz;         // samples, 1/depth
    float u, v;
    float diffuse, specular;  // shading factor, highlight in grey levels
  };
  struct Batch {
    const MeshPart* part;
    size_t first;  // into vertices_
  };
  enum Owner : std::uint8_t { none = 0, tool = 1, body = 2 };

  void shade(ScreenVertex& s, const Material& m) const;
  void draw_triangle(const ScreenVertex* a, const ScreenVertex* b, const ScreenVertex* c,
                     const Material& m, Owner owner);

  Intrinsics camera_;
  int ss_;
  Eigen::Vector3f light_;
  float near_;
  std::vector<ScreenVertex> vertices_;
  std::vector<Batch> batches_;
  float min_u_, min_v_, max_u_, max_v_;
  cv::Rect roi_;  // in pixels; the buffers hold roi_ * ss_ samples
  int stride_ = 0;
  std::vector<float> depth_;  // 1/z, 0 = empty
  std::vector<cv::Vec3b> colour_;
  std::vector<std::uint8_t> owner_;
  std::vector<int> span_lo_, span_hi_;  // per sample row: the columns triangles were scanned in
};

}  // namespace tipflow::camera::detail
