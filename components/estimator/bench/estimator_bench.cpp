// Median wall time of one batch estimate (200 observations) on one core.
#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace tipflow::estimator;
namespace syn = tipflow::estimator::synthetic;

namespace {

double median_ms(const std::vector<Observation>& obs, int repeats, double* error_mm) {
    std::vector<double> ms;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const Estimate e = estimate_tip(syn::camera(), obs);
        const auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        *error_mm = 1e3 * (e.tip_hand - syn::kTip).norm();
    }
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    return ms[ms.size() / 2];
}

}  // namespace

int main() {
    for (double outliers : {0.0, 0.2, 0.4}) {
        const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, outliers, 99u);
        double err = 0.0;
        const double ms = median_ms(obs, 101, &err);
        std::printf("200 observations, %2.0f%% outliers: median %.3f ms per estimate (error %.2f mm)\n",
                    100 * outliers, ms, err);
    }
    return 0;
}
