#include "affine_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace tipflow::edge_motion {

namespace {

// Residual p - M q in the current image, q = p - d. Its covariance is A cov A^T with A the linear
// part of M; between consecutive frames A ~ I, so cov itself is used.
cv::Vec2d residual(const cv::Matx23d& M, const MotionEdge& e) {
  const double qx = e.p.x - e.d.x, qy = e.p.y - e.d.y;
  return {e.p.x - (M(0, 0) * qx + M(0, 1) * qy + M(0, 2)), e.p.y - (M(1, 0) * qx + M(1, 1) * qy + M(1, 2))};
}

cv::Matx22d information(const MotionEdge& e) { return cv::Matx22d(e.cov(0, 0), e.cov(0, 1), e.cov(1, 0), e.cov(1, 1)).inv(); }

double mahalanobis(const cv::Vec2d& r, const cv::Matx22d& W) {
  return std::sqrt(std::max(0.0, r[0] * (W(0, 0) * r[0] + W(0, 1) * r[1]) + r[1] * (W(1, 0) * r[0] + W(1, 1) * r[1])));
}

cv::Matx23d median_translation(const std::vector<MotionEdge>& edges) {
  cv::Matx23d M(1, 0, 0, 0, 1, 0);
  if (edges.empty()) return M;
  std::vector<float> dx, dy;
  for (const auto& e : edges) {
    dx.push_back(e.d.x);
    dy.push_back(e.d.y);
  }
  const auto mid = dx.size() / 2;
  std::nth_element(dx.begin(), dx.begin() + mid, dx.end());
  std::nth_element(dy.begin(), dy.begin() + mid, dy.end());
  M(0, 2) = dx[mid];
  M(1, 2) = dy[mid];
  return M;
}

double robust_weight(double m, bool huber_stage, const Params& params) {
  if (huber_stage) return m <= params.huber_k ? 1.0 : params.huber_k / m;
  if (m >= params.tukey_c) return 0.0;
  const double u = 1.0 - (m / params.tukey_c) * (m / params.tukey_c);
  return u * u;
}

// The normal equations of one weighted least-squares step (below) are sum_i w_i C_i with C_i
// fixed by the edge: N[3a+u][3k+v] = W_i(a,k) phi_u phi_v and b[3a+u] = (W_i p)_a phi_u, with
// phi = (q - c, 1), p - c the edge's positions centred on `c` for conditioning. W_i and phi_u
// phi_v are symmetric, so 18 entries of N and the 6 of b determine the system.
constexpr int kTerms = 24;
using Terms = std::array<double, kTerms>;

Terms normal_terms(const MotionEdge& e, const cv::Matx22d& W, cv::Point2d c) {
  const double phi[3] = {e.p.x - e.d.x - c.x, e.p.y - e.d.y - c.y, 1.0};
  const double px = e.p.x - c.x, py = e.p.y - c.y;
  const double Wp[2] = {W(0, 0) * px + W(0, 1) * py, W(1, 0) * px + W(1, 1) * py};
  const double Wak[3] = {W(0, 0), W(0, 1), W(1, 1)};  // blocks (0,0), (0,1), (1,1)
  Terms t{};
  int n = 0;
  for (double wak : Wak)
    for (int u = 0; u < 3; ++u)
      for (int v = u; v < 3; ++v) t[n++] = wak * (phi[u] * phi[v]);
  for (int a = 0; a < 2; ++a)
    for (int u = 0; u < 3; ++u) t[n++] = Wp[a] * phi[u];
  return t;
}

// One weighted least-squares step: minimise sum_i w_i r_i^T W_i r_i over the 6 affine entries,
// with r_i = p_i - M q_i, in coordinates centred on `c`. False if degenerate.
bool solve_step(const std::vector<Terms>& terms, const std::vector<double>& w, cv::Point2d c, cv::Matx23d& M) {
  Terms sum{};
  for (size_t i = 0; i < terms.size(); ++i) {
    if (w[i] <= 0.0) continue;
    for (int k = 0; k < kTerms; ++k) sum[k] += w[i] * terms[i][k];
  }
  Eigen::Matrix<double, 6, 6> N;
  Eigen::Matrix<double, 6, 1> b;
  int n = 0;
  for (const auto& [a, k] : {std::pair{0, 0}, std::pair{0, 1}, std::pair{1, 1}})
    for (int u = 0; u < 3; ++u)
      for (int v = u; v < 3; ++v) {
        const double x = sum[n++];
        N(3 * a + u, 3 * k + v) = N(3 * a + v, 3 * k + u) = N(3 * k + u, 3 * a + v) = N(3 * k + v, 3 * a + u) = x;
      }
  for (int i = 0; i < 6; ++i) b[i] = sum[n++];
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(N);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-9 * ldlt.vectorD().maxCoeff())) return false;
  const Eigen::Matrix<double, 6, 1> m = ldlt.solve(b);
  // Undo the centring: p - c = A (q - c) + t'  =>  p = A q + (t' + c - A c).
  M = cv::Matx23d(m[0], m[1], m[2] + c.x - m[0] * c.x - m[1] * c.y, m[3], m[4], m[5] + c.y - m[3] * c.x - m[4] * c.y);
  return true;
}

}  // namespace

double affine_mahalanobis(const cv::Matx23d& M, const MotionEdge& edge) {
  return mahalanobis(residual(M, edge), information(edge));
}

// Weighted least squares with each edge's inverse covariance, so an edge constrains the fit only
// across its length; cv::estimateAffine2D would treat every edge as an isotropic point match and
// let the aperture problem drag the fit along straight edges. IRLS: Huber first (convex, so it
// converges from the median-translation start), then Tukey's biweight to drop independent movers.
AffineFit fit_affine(const std::vector<MotionEdge>& edges, const Params& params) {
  cv::Matx23d M = median_translation(edges);
  std::vector<cv::Matx22d> W;
  W.reserve(edges.size());
  cv::Point2d c(0, 0);
  for (const auto& e : edges) {
    W.push_back(information(e));
    c += cv::Point2d(e.p.x, e.p.y);
  }
  if (!edges.empty()) c *= 1.0 / static_cast<double>(edges.size());
  std::vector<Terms> terms;
  terms.reserve(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) terms.push_back(normal_terms(edges[i], W[i], c));

  // Each stage stops early once the model moves every point of a 1000 px image by < 1e-3 px.
  std::vector<double> w(edges.size());
  const int huber_iterations = (params.affine_iterations + 1) / 2;
  for (int it = 0; it < params.affine_iterations; ++it) {
    const bool huber_stage = it < huber_iterations;
    for (size_t i = 0; i < edges.size(); ++i)
      w[i] = robust_weight(mahalanobis(residual(M, edges[i]), W[i]), huber_stage, params);
    const cv::Matx23d before = M;
    if (!solve_step(terms, w, c, M)) break;
    const cv::Matx23d change = M - before;
    const double moved = 1000.0 * (std::abs(change(0, 0)) + std::abs(change(0, 1)) + std::abs(change(1, 0)) + std::abs(change(1, 1))) +
                         std::abs(change(0, 2)) + std::abs(change(1, 2));
    if (moved < 1e-3) {
      if (!huber_stage) break;
      it = huber_iterations - 1;
    }
  }
  int inliers = 0;
  for (size_t i = 0; i < edges.size(); ++i)
    if (mahalanobis(residual(M, edges[i]), W[i]) < params.tukey_c) ++inliers;
  return {M, inliers};
}

}  // namespace tipflow::edge_motion
