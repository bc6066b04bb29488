#include "geometry.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

namespace tipflow::camera::detail {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double signed_pow(double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); }

// Quad grid (rows x cols vertices) into two triangles per cell, wound so that
// the face normal points out of a surface whose rows climb +z and whose
// columns turn counter-clockwise about z.
void add_grid_triangles(MeshPart& part, int rows, int cols) {
  for (int i = 0; i + 1 < rows; ++i) {
    for (int j = 0; j + 1 < cols; ++j) {
      const int a = i * cols + j, b = a + 1, c = a + cols, d = c + 1;
      part.triangles.push_back({a, b, d});
      part.triangles.push_back({a, d, c});
    }
  }
}

void place_vertices(MeshPart& part, const Eigen::Isometry3d& place) {
  const Eigen::Isometry3f p = place.cast<float>();
  for (auto& v : part.vertices) v.p = p * v.p;
}

}  // namespace

MeshPart lathe(const std::vector<Ring>& profile, int segments, const Material& material,
               const Eigen::Isometry3d& place) {
  MeshPart part;
  part.material = material;
  std::vector<double> arc(profile.size(), 0.0);
  for (size_t i = 1; i < profile.size(); ++i)
    arc[i] = arc[i - 1] + std::hypot(profile[i].z - profile[i - 1].z, profile[i].rx - profile[i - 1].rx);
  const double total = arc.empty() || arc.back() <= 0 ? 1.0 : arc.back();
  for (size_t i = 0; i < profile.size(); ++i) {
    const Ring& r = profile[i];
    const double ry = r.ry < 0 ? r.rx : r.ry;
    for (int j = 0; j <= segments; ++j) {
      const double phi = kTwoPi * j / segments;
      part.vertices.push_back({Eigen::Vector3f(r.rx * std::cos(phi), ry * std::sin(phi), r.z),
                               Eigen::Vector3f::Zero(),
                               Eigen::Vector2f(float(j) / segments, arc[i] / total)});
    }
  }
  add_grid_triangles(part, int(profile.size()), segments + 1);
  compute_normals(part);
  place_vertices(part, place);
  for (auto& v : part.vertices) v.n = (place.linear().cast<float>() * v.n).normalized();
  return part;
}

MeshPart disc(double z, double rx, double ry, Facing facing, int segments, const Material& material,
              const Eigen::Isometry3d& place) {
  MeshPart part;
  part.material = material;
  part.vertices.push_back({Eigen::Vector3f(0, 0, z), Eigen::Vector3f::UnitZ(), Eigen::Vector2f(0.5f, 0.5f)});
  for (int j = 0; j < segments; ++j) {
    const double phi = kTwoPi * j / segments;
    const double c = std::cos(phi), s = std::sin(phi);
    part.vertices.push_back({Eigen::Vector3f(rx * c, ry * s, z), Eigen::Vector3f::UnitZ(),
                             Eigen::Vector2f(0.5f + 0.5f * c, 0.5f + 0.5f * s)});
    const int next = 1 + (j + 1) % segments;
    if (facing == Facing::up) part.triangles.push_back({0, 1 + j, next});
    else part.triangles.push_back({0, next, 1 + j});
  }
  place_vertices(part, place);
  const float sign = facing == Facing::up ? 1.0f : -1.0f;
  const Eigen::Vector3f n = place.linear().cast<float>() * Eigen::Vector3f(0, 0, sign);
  for (auto& v : part.vertices) v.n = n;
  return part;
}

MeshPart superellipsoid(const Eigen::Vector3d& semi_axes, double n, int segments, int stacks,
                        const Material& material, const Eigen::Isometry3d& place) {
  MeshPart part;
  part.material = material;
  const double e = 2.0 / n;
  for (int i = 0; i <= stacks; ++i) {
    const double theta = -std::numbers::pi / 2 + std::numbers::pi * i / stacks;
    const double ct = signed_pow(std::cos(theta), e), st = signed_pow(std::sin(theta), e);
    for (int j = 0; j <= segments; ++j) {
      const double phi = kTwoPi * j / segments;
      const Eigen::Vector3f p(semi_axes.x() * ct * signed_pow(std::cos(phi), e),
                              semi_axes.y() * ct * signed_pow(std::sin(phi), e), semi_axes.z() * st);
      part.vertices.push_back({p, Eigen::Vector3f::Zero(),
                               Eigen::Vector2f(float(j) / segments, float(i) / stacks)});
    }
  }
  add_grid_triangles(part, stacks + 1, segments + 1);
  compute_normals(part);
  place_vertices(part, place);
  for (auto& v : part.vertices) v.n = (place.linear().cast<float>() * v.n).normalized();
  return part;
}

void compute_normals(MeshPart& part) {
  using Key = std::tuple<long, long, long>;
  auto key = [](const Eigen::Vector3f& p) {
    return Key{std::lround(p.x() * 1e6), std::lround(p.y() * 1e6), std::lround(p.z() * 1e6)};
  };
  std::map<Key, Eigen::Vector3f> sum;
  for (const auto& t : part.triangles) {
    const auto& a = part.vertices[t[0]].p;
    const Eigen::Vector3f fn = (part.vertices[t[1]].p - a).cross(part.vertices[t[2]].p - a);
    for (int k : t) {
      auto [it, fresh] = sum.try_emplace(key(part.vertices[k].p), Eigen::Vector3f::Zero());
      it->second += fn;
    }
  }
  for (auto& v : part.vertices) {
    const auto it = sum.find(key(v.p));
    const Eigen::Vector3f n = it == sum.end() ? Eigen::Vector3f::Zero() : it->second;
    v.n = n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
  }
}

}  // namespace tipflow::camera::detail
