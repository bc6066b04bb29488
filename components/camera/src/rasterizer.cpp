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
  s.diffuse = m.ambient + m.diffuse * std::max(0.0f, s.n.dot(light_));
  s.specular = m.specular > 0 ? 255.0f * m.specular * std::pow(std::max(0.0f, s.n.dot(half)), m.shininess) : 0.0f;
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
  span_lo_.assign(size_t(roi_.height) * ss_, stride_);
  span_hi_.assign(size_t(roi_.height) * ss_, -1);
  for (const Batch& b : batches_) {
    const ScreenVertex* sv = vertices_.data() + b.first;
    const Owner owner = b.part->is_tool ? Owner::tool : Owner::body;
    for (const auto& t : b.part->triangles) {
      const ScreenVertex *a = sv + t[0], *c = sv + t[1], *d = sv + t[2];
      if (a->iz == 0 || c->iz == 0 || d->iz == 0) continue;  // crosses the near plane: not drawn
      // Surfaces are closed or modelled on both sides (cup and neck walls), so
      // a triangle facing away from the camera is always hidden: cull it.
      const Eigen::Vector3f fn = (c->p - a->p).cross(d->p - a->p);
      if ((fn.dot(-a->p) > 0) != (fn.dot(a->n + c->n + d->n) > 0)) continue;
      draw_triangle(a, c, d, b.part->material, owner);
    }
  }
}

void Rasterizer::draw_triangle(const ScreenVertex* a, const ScreenVertex* b, const ScreenVertex* c,
                               const Material& m, Owner owner) {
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

  // Attributes divided by depth are linear in the image: q = sum_i (w_i / area) q_i.
  constexpr int kq = 5;  // 1/z, u/z, v/z, diffuse/z, specular/z
  const ScreenVertex* v[3] = {a, b, c};
  float q[3][kq];
  for (int i = 0; i < 3; ++i) {
    const float iz = v[i]->iz / area;
    q[i][0] = iz, q[i][1] = v[i]->u * iz, q[i][2] = v[i]->v * iz, q[i][3] = v[i]->diffuse * iz,
    q[i][4] = v[i]->specular * iz;
  }
  const float d[3] = {-(c->y - b->y), -(a->y - c->y), -(b->y - a->y)};  // edge steps along x
  float dq[kq];
  for (int k = 0; k < kq; ++k) dq[k] = d[0] * q[0][k] + d[1] * q[1][k] + d[2] * q[2][k];
  // Raw pointers in locals: byte stores may alias anything, and would make the
  // compiler reload every member and Mat field per sample.
  const uchar* texels = m.texture.data;
  const size_t tex_step = m.texture.step[0];
  const int tw = m.texture.cols, th = m.texture.rows;
  float* depth = depth_.data();
  std::uint8_t* owners = owner_.data();
  cv::Vec3b* colour = colour_.data();
  int* span_lo = span_lo_.data();
  int* span_hi = span_hi_.data();
  // Edge functions at the first sample of the first row, their steps per row,
  // and 1/step along x to find each row's span without a division per row.
  const float px0 = float(xmin) + ox, py0 = float(ymin) + oy;
  float e[3] = {edge(b, c, px0, py0), edge(c, a, px0, py0), edge(a, b, px0, py0)};
  const float ey[3] = {c->x - b->x, a->x - c->x, b->x - a->x};
  float inv_d[3];
  for (int i = 0; i < 3; ++i) inv_d[i] = d[i] != 0 ? 1.0f / d[i] : 0.0f;
  for (int y = ymin; y <= ymax; ++y, e[0] += ey[0], e[1] += ey[1], e[2] += ey[2]) {
    // Scan only the span where all three edge functions can be >= 0 (thin
    // triangles have bounding boxes far larger than themselves), with a
    // sample or two of slack; the exact test stays per sample.
    int first = 0, last = xmax - xmin;
    for (int i = 0; i < 3; ++i) {
      const float cross = std::clamp(-e[i] * inv_d[i], -1e6f, 1e6f);  // where edge i crosses zero
      if (d[i] > 0) first = std::max(first, int(cross) - 1);
      else if (d[i] < 0) last = std::min(last, int(cross) + 1);
      else if (e[i] < 0) first = last + 1;
    }
    if (first > last) continue;
    span_lo[y] = std::min(span_lo[y], xmin + first);
    span_hi[y] = std::max(span_hi[y], xmin + last);
    float w0 = e[0] + d[0] * first, w1 = e[1] + d[1] * first, w2 = e[2] + d[2] * first;
    float r[kq];
    for (int k = 0; k < kq; ++k) r[k] = w0 * q[0][k] + w1 * q[1][k] + w2 * q[2][k];
    const size_t row = size_t(y) * stride_;
    for (int x = xmin + first; x <= xmin + last; ++x) {
      const size_t idx = row + x;
      if (w0 >= 0 && w1 >= 0 && w2 >= 0 && r[0] > depth[idx]) {
        depth[idx] = r[0];
        owners[idx] = owner;
        const float z = 1.0f / r[0];
        const int tx = std::clamp(int(r[1] * z * tw), 0, tw - 1);
        const int ty = std::clamp(int((1.0f - r[2] * z) * th), 0, th - 1);
        const float diffuse = r[3] * z, specular = r[4] * z;
        const uchar* t = texels + ty * tex_step + tx * 3;
        colour[idx] = cv::Vec3b(cv::saturate_cast<uchar>(t[0] * diffuse + specular),
                                cv::saturate_cast<uchar>(t[1] * diffuse + specular),
                                cv::saturate_cast<uchar>(t[2] * diffuse + specular));
      }
      w0 += d[0], w1 += d[1], w2 += d[2];
      for (int k = 0; k < kq; ++k) r[k] += dq[k];
    }
  }
}

void Rasterizer::composite(cv::Mat& bgr) const {
  if (roi_.empty()) return;
  const int n = ss_ * ss_;
  for (int y = 0; y < roi_.height; ++y) {
    // Only the columns some triangle was scanned in can be covered.
    int lo = stride_, hi = -1;
    for (int j = 0; j < ss_; ++j)
      lo = std::min(lo, span_lo_[y * ss_ + j]), hi = std::max(hi, span_hi_[y * ss_ + j]);
    if (hi < lo) continue;
    cv::Vec3b* out = bgr.ptr<cv::Vec3b>(roi_.y + y) + roi_.x;
    for (int x = lo / ss_; x <= hi / ss_; ++x) {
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
