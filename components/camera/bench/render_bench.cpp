// Median time per rendered frame for each tool on one core, with the default
// 640x480 config (video background, anti-aliasing, sensor noise), over a
// 15 s hand sweep of 200 frames as in paper §6. Prints one line per tool.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/camera/hand_sweep.hpp"
#include "tipflow/camera/sim_renderer.hpp"
#include "tipflow/camera/tools.hpp"

namespace cam = tipflow::camera;
using Clock = std::chrono::steady_clock;

static double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

static void bench(const std::string& name, bool anti_aliasing) {
  cam::RenderConfig config;
  config.tool = name;
  config.anti_aliasing = anti_aliasing;
  const auto t0 = Clock::now();
  cam::SimRenderer renderer(config);
  const double startup = ms_since(t0);
  std::vector<double> ms;
  for (int k = 0; k < 200; ++k) {
    const double t = 15.0 * k / 200;
    const cam::RenderInput in{cam::hand_sweep_pose(t), std::nullopt, t};
    const auto f0 = Clock::now();
    const cam::RenderOutput out = renderer.render(in);
    ms.push_back(ms_since(f0));
    if (out.bgr.empty()) std::printf("empty frame\n");
  }
  std::sort(ms.begin(), ms.end());
  std::printf("%-12s aa=%d  median %.2f ms  p90 %.2f ms  max %.2f ms  (start-up %.0f ms)\n", name.c_str(),
              int(anti_aliasing), ms[ms.size() / 2], ms[ms.size() * 9 / 10], ms.back(), startup);
}

int main() {
  cv::setNumThreads(1);
  try {
    for (const std::string& name : cam::tool_names()) bench(name, true);
    bench("screwdriver", false);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
