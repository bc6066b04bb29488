#include "search.hpp"

#include "initialisation.hpp"
#include "tipflow/estimator/types.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <string>

namespace tipflow::estimator::detail {

namespace {

double objective(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
    const auto* model = static_cast<const CostModel*>(data);
    return model->neg_log_posterior(Eigen::Vector3d(x[0], x[1], x[2]));
}

}  // namespace

std::vector<Optimum> optimise_from(const CostModel& model, const Config& config,
                                   const std::vector<Eigen::Vector3d>& starts) {
    nlopt::opt opt(nlopt::LN_NELDERMEAD, 3);
    opt.set_min_objective(objective, const_cast<CostModel*>(&model));
    opt.set_initial_step(config.nm_initial_step);
    opt.set_xtol_abs(config.nm_xtol);
    opt.set_maxeval(config.nm_max_evaluations);

    std::vector<Optimum> found;
    std::vector<double> x(3);
    for (const Eigen::Vector3d& s : starts) {
        x = {s.x(), s.y(), s.z()};
        double f = 0.0;
        try {
            opt.optimize(x, f);
        } catch (const nlopt::roundoff_limited&) {
            // x holds the best point found, which is all we need.
            f = model.neg_log_posterior(Eigen::Vector3d(x[0], x[1], x[2]));
        } catch (const std::exception& e) {
            throw EstimatorError(std::string("Nelder-Mead failed: ") + e.what());
        }
        found.push_back({Eigen::Vector3d(x[0], x[1], x[2]), f});
    }
    std::sort(found.begin(), found.end(),
              [](const Optimum& a, const Optimum& b) { return a.cost < b.cost; });
    std::vector<Optimum> merged;
    for (const Optimum& o : found) {
        const bool same = std::any_of(merged.begin(), merged.end(), [&](const Optimum& m) {
            return (m.x - o.x).norm() < config.merge_radius ||
                   image_separation(model, m.x, o.x) < config.sigma_t_px;
        });
        if (!same) merged.push_back(o);
    }
    return merged;
}

Eigen::Matrix3d hessian(const CostModel& model, const Eigen::Vector3d& x, double h) {
    Eigen::Matrix3d H;
    const double f0 = model.neg_log_posterior(x);
    const Eigen::Matrix3d E = Eigen::Matrix3d::Identity() * h;
    for (int i = 0; i < 3; ++i) {
        const double fp = model.neg_log_posterior(x + E.col(i));
        const double fm = model.neg_log_posterior(x - E.col(i));
        H(i, i) = (fp - 2.0 * f0 + fm) / (h * h);
        for (int j = i + 1; j < 3; ++j) {
            const double fpp = model.neg_log_posterior(x + E.col(i) + E.col(j));
            const double fpm = model.neg_log_posterior(x + E.col(i) - E.col(j));
            const double fmp = model.neg_log_posterior(x - E.col(i) + E.col(j));
            const double fmm = model.neg_log_posterior(x - E.col(i) - E.col(j));
            H(i, j) = H(j, i) = (fpp - fpm - fmp + fmm) / (4.0 * h * h);
        }
    }
    return H;
}

}  // namespace tipflow::estimator::detail
