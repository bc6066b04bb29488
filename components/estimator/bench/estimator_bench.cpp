// Median wall time of one batch estimate (200 observations) on one core,
// of the tool-end fit to every frame (fit_end) on 200 frames, and of reading
// one 640x480 frame's end again in its pixels (profile_end).
#include "synthetic.hpp"
#include "tipflow/estimator/end_profile.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/estimator/tool_end.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

using namespace tipflow::estimator;
namespace syn = tipflow::estimator::synthetic;

namespace {

// Median wall time of `runs` calls of `step` [ms].
double median_ms(int runs, const std::function<void()>& step) {
    std::vector<double> ms;
    for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        step();
        const auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    return ms[ms.size() / 2];
}

}  // namespace

int main() {
    for (double outliers : {0.0, 0.2, 0.4}) {
        const auto obs = syn::single_candidate_sequence(200, syn::kTip, 2.0, outliers, 99u);
        double err = 0.0;
        const double ms = median_ms(101, [&] { err = 1e3 * (estimate_tip(syn::camera(), obs).tip_hand - syn::kTip).norm(); });
        std::printf("200 observations, %2.0f%% outliers: median %.3f ms per estimate (error %.2f mm)\n",
                    100 * outliers, ms, err);
    }
    // fit_end from an end 4 mm off along the line of sight, for a pointed
    // end and for a flat face (15 mm), the axis upright and leaning 0.25 rad
    // toward the camera (a tilt to find, and the frames measured twice).
    const Eigen::Vector3d end(0.0, 0.0, 0.2);
    for (const double face : {0.0, 0.015})
        for (const double lean : {0.0, 0.25}) {
            const Eigen::Vector3d axis(std::sin(lean), 0.0, std::cos(lean));
            std::vector<EdgeFrame> frames;
            for (const auto& T : syn::turning_hand_poses(200, 17, end))
                frames.push_back(syn::faced_frame(syn::camera(), T, end, axis, face, face > 0 ? face : 0.008));
            double err = 0.0;
            const double ms = median_ms(21, [&] {
                const auto f = fit_end(syn::camera(), frames, end - Eigen::Vector3d(0.004, 0, 0),
                                       Eigen::Vector3d::UnitZ(), face > 0 ? face : 0.008);
                err = f ? 1e3 * (f->end - end).norm() : -1.0;
            });
            std::printf("fit_end, 200 frames, %s end, axis leaning %.2f rad: median %.2f ms (error %.2f mm)\n",
                        face > 0 ? "flat" : "pointed", lean, ms, err);
        }
    // profile_end on one frame: a dark bar 4 px wide ending at the tool's
    // end, the model's end 1 mm short; the width known, and not (a thin tool).
    const Eigen::Isometry3d T = syn::turning_hand_poses(1, 17, end).front();
    const Eigen::Vector2d e = predict(syn::camera(), T, end);
    const Eigen::Vector2d b = predict(syn::camera(), T, end - Eigen::Vector3d(0, 0, 0.1));
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
    cv::line(frame, cv::Point2d(b.x(), b.y()), cv::Point2d(e.x(), e.y()), cv::Scalar(60, 60, 60), 4);
    for (const double width : {0.004, 0.0}) {
        EndModel model;
        model.end = end - Eigen::Vector3d(0, 0, 0.001);
        model.width = width;
        bool read = false;
        const double ms = median_ms(1001, [&] { read = profile_end(frame, syn::camera(), T, model).has_value(); });
        std::printf("profile_end, one 640x480 frame, %s: median %.1f us (%s)\n",
                    width > 0 ? "width known" : "thin tool, sides first", 1e3 * ms, read ? "end read" : "no end read");
    }
    return 0;
}
