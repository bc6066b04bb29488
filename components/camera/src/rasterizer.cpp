#include "rasterizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tipflow::camera::detail {

Rasterizer::Rasterizer(const Intrinsics& camera, int supersample, const Eigen::Vector3d& light_dir,
                       double near_plane)
    : camera_(camera), ss_(supersample), light_(light_dir.normalized().cast<float>()),
      near_(float(near_plane)) {
  clear();
}

void Rasterizer::clear() {
  vertices_.clear();
  batches_.clear();
  min_u_ = min_v_ = std::numeric_limits<float>::max();
  max_u_ = max_v_ = std::numeric_limits<float>::lowest();
  roi_ = cv::Rect();
}

void Rasterizer::shade(ScreenVertex& s, const Material& m) const {
  const Eigen::Vector3f view = -s.p.normalized();
  const Eigen::Vector3f half = (view + light_).normalized();
  auto light = [&](const Eigen::Vector3f& n, float& diffuse, float& specular) {
    diffuse = m.ambient + m.diffuse * std::max(0.0f, n.dot(light_));
    const float h = std::max(0.0f, n.dot(half));
    specular = m.specular > 0 ? m.specular * std::pow(h, m.shininess) : 0.0f;
  };
  light(s.n, s.front_diffuse, s.front_specular);
  light(-s.n, s.back_diffuse, s.back_specular);
}

void Rasterizer::add(const MeshPart& part, const Eigen::Isometry3d& T_cam_part) {
  const Eigen::Isometry3f T = T_cam_part.cast<float>();
  batches_.push_back({&part, vertices_.size()});
  const float s = float(ss_);
  for (const Vertex& v : part.vertices) {
    ScreenVertex sv;
    sv.p = T * v.p;
    sv.n = T.linear() * v.n;
    sv.iz = sv.p.z() > near_ ? 1.0f / sv.p.z() : 0.0f;
    const float u = camera_.fx * sv.p.x() * sv.iz + camera_.cx;
    const float w = camera_.fy * sv.p.y() * sv.iz + camera_.cy;
    sv.x = (u + 0.5f) * s - 0.5f;  // sample coordinates: sample (0, 0) centred on its integer position
    sv.y = (w + 0.5f) * s - 0.5f;
    sv.u = v.uv.x();
    sv.v = v.uv.y();
    shade(sv, part.material);
    if (sv.iz > 0) {
      min_u_ = std::min(min_u_, u), max_u_ = std::max(max_u_, u);
      min_v_ = std::min(min_v_, w), max_v_ = std::max(max_v_, w);
    }
    vertices_.push_back(sv);
  }
}

void Rasterizer::rasterise() {
  if (max_u_ < min_u_) return;
  const cv::Rect image(0, 0, camera_.width, camera_.height);
  const int x0 = int(std::floor(std::max(min_u_, -1.0f))) - 1, y0 = int(std::floor(std::max(min_v_, -1.0f))) - 1;
  const int x1 = int(std::ceil(std::min(max_u_, float(camera_.width)))) + 2;
  const int y1 = int(std::ceil(std::min(max_v_, float(camera_.height)))) + 2;
  roi_ = cv::Rect(x0, y0, x1 - x0, y1 - y0) & image;
  if (roi_.empty()) return;
  stride_ = roi_.width * ss_;
  const size_t n = size_t(stride_) * roi_.height * ss_;
  depth_.assign(n, 0.0f);
  colour_.resize(n);
  owner_.assign(n, Owner::none);
  for (const Batch& b : batches_) {
    const ScreenVertex* sv = vertices_.data() + b.first;
    const Owner owner = b.part->is_tool ? Owner::tool : Owner::body;
    for (const auto& t : b.part->triangles) {
      const ScreenVertex *a = sv + t[0], *c = sv + t[1], *d = sv + t[2];
      if (a->iz == 0 || c->iz == 0 || d->iz == 0) continue;  // crosses the near plane: not drawn
      const Eigen::Vector3f fn = (c->p - a->p).cross(d->p - a->p);
      const bool viewer_side = fn.dot(-a->p) > 0;
      const bool normal_side = fn.dot(a->n + c->n + d->n) > 0;
      draw_triangle(a, c, d, viewer_side == normal_side, b.part->material, owner);
    }
  }
}

void Rasterizer::draw_triangle(const ScreenVertex* a, const ScreenVertex* b, const ScreenVertex* c,
                               bool front, const Material& m, Owner owner) {
  auto edge = [](const ScreenVertex* p, const ScreenVertex* q, float x, float y) {
    return (q->x - p->x) * (y - p->y) - (q->y - p->y) * (x - p->x);
  };
  float area = edge(a, b, c->x, c->y);
  if (std::abs(area) < 1e-9f) return;
  if (area < 0) std::swap(b, c), area = -area;
  const float ox = float(roi_.x * ss_), oy = float(roi_.y * ss_);
  const int xmin = std::max(0, int(std::ceil(std::min({a->x, b->x, c->x}) - ox)));
  const int xmax = std::min(stride_ - 1, int(std::floor(std::max({a->x, b->x, c->x}) - ox)));
  const int ymin = std::max(0, int(std::ceil(std::min({a->y, b->y, c->y}) - oy)));
  const int ymax = std::min(roi_.height * ss_ - 1, int(std::floor(std::max({a->y, b->y, c->y}) - oy)));
  if (xmin > xmax || ymin > ymax) return;

  // Attributes divided by depth interpolate linearly in the image.
  const float inv = 1.0f / area;
  const float dif[3] = {front ? a->front_diffuse : a->back_diffuse, front ? b->front_diffuse : b->back_diffuse,
                        front ? c->front_diffuse : c->back_diffuse};
  const float spc[3] = {front ? a->front_specular : a->back_specular, front ? b->front_specular : b->back_specular,
                        front ? c->front_specular : c->back_specular};
  const ScreenVertex* v[3] = {a, b, c};
  const cv::Mat& tex = m.texture;
  const int tw = tex.cols, th = tex.rows;
  for (int y = ymin; y <= ymax; ++y) {
    const float py = float(y) + oy;
    const float px0 = float(xmin) + ox;
    float w0 = edge(b, c, px0, py), w1 = edge(c, a, px0, py), w2 = edge(a, b, px0, py);
    const float d0 = -(c->y - b->y), d1 = -(a->y - c->y), d2 = -(b->y - a->y);
    for (int x = xmin; x <= xmax; ++x, w0 += d0, w1 += d1, w2 += d2) {
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      const float l0 = w0 * inv * v[0]->iz, l1 = w1 * inv * v[1]->iz, l2 = w2 * inv * v[2]->iz;
      const float iz = l0 + l1 + l2;
      const size_t idx = size_t(y) * stride_ + x;
      if (iz <= depth_[idx]) continue;
      depth_[idx] = iz;
      owner_[idx] = owner;
      const float k = 1.0f / iz;
      const float tu = (l0 * v[0]->u + l1 * v[1]->u + l2 * v[2]->u) * k;
      const float tv = (l0 * v[0]->v + l1 * v[1]->v + l2 * v[2]->v) * k;
      const float diffuse = (l0 * dif[0] + l1 * dif[1] + l2 * dif[2]) * k;
      const float specular = 255.0f * (l0 * spc[0] + l1 * spc[1] + l2 * spc[2]) * k;
      const int tx = std::clamp(int(tu * tw), 0, tw - 1);
      const int ty = std::clamp(int((1.0f - tv) * th), 0, th - 1);
      const cv::Vec3b& t = tex.at<cv::Vec3b>(ty, tx);
      colour_[idx] = cv::Vec3b(cv::saturate_cast<uchar>(t[0] * diffuse + specular),
                               cv::saturate_cast<uchar>(t[1] * diffuse + specular),
                               cv::saturate_cast<uchar>(t[2] * diffuse + specular));
    }
  }
}

void Rasterizer::composite(cv::Mat& bgr) const {
  if (roi_.empty()) return;
  const int n = ss_ * ss_;
  for (int y = 0; y < roi_.height; ++y) {
    cv::Vec3b* out = bgr.ptr<cv::Vec3b>(roi_.y + y) + roi_.x;
    for (int x = 0; x < roi_.width; ++x) {
      int covered = 0, sum[3] = {0, 0, 0};
      for (int j = 0; j < ss_; ++j) {
        const size_t row = size_t(y * ss_ + j) * stride_ + size_t(x) * ss_;
        for (int i = 0; i < ss_; ++i) {
          if (owner_[row + i] == Owner::none) continue;
          ++covered;
          const cv::Vec3b& c = colour_[row + i];
          sum[0] += c[0], sum[1] += c[1], sum[2] += c[2];
        }
      }
      if (covered == 0) continue;
      const int rest = n - covered;
      for (int ch = 0; ch < 3; ++ch) out[x][ch] = uchar((sum[ch] + rest * out[x][ch] + n / 2) / n);
    }
  }
}

bool Rasterizer::body_in_front(double u, double v, double z) const {
  if (roi_.empty() || z <= 0) return false;
  const int x = int(std::lround((u + 0.5) * ss_ - 0.5)) - roi_.x * ss_;
  const int y = int(std::lround((v + 0.5) * ss_ - 0.5)) - roi_.y * ss_;
  if (x < 0 || y < 0 || x >= stride_ || y >= roi_.height * ss_) return false;
  const size_t idx = size_t(y) * stride_ + x;
  return owner_[idx] == Owner::body && depth_[idx] > float(1.0 / z);
}

}  // namespace tipflow::camera::detail
