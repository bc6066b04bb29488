// Median time per rendered frame for each tool on one core, with the default
// 640x480 config (video background, anti-aliasing, sensor noise), over a
// 15 s hand sweep of 200 frames as in paper §6. Prints one line per tool.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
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

// CPU time of this thread: on a machine shared with other jobs it measures the
// renderer's own work, where wall time also counts waiting for a core.
static double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

static void bench(const std::string& name, bool anti_aliasing) {
  cam::RenderConfig config;
  config.tool = name;
  config.anti_aliasing = anti_aliasing;
  const auto t0 = Clock::now();
  cam::SimRenderer renderer(config);
  const double startup = ms_since(t0);
  std::vector<double> wall, cpu;
  for (int k = 0; k < 200; ++k) {
    const double t = 15.0 * k / 200;
    const cam::RenderInput in{cam::hand_sweep_pose(t), std::nullopt, t};
    const auto f0 = Clock::now();
    const double c0 = thread_cpu_ms();
    const cam::RenderOutput out = renderer.render(in);
    cpu.push_back(thread_cpu_ms() - c0);
    wall.push_back(ms_since(f0));
    if (out.bgr.empty()) std::printf("empty frame\n");
  }
  std::printf("%-12s aa=%d  median per frame: %.2f ms cpu, %.2f ms wall  (start-up %.0f ms wall)\n", name.c_str(),
              int(anti_aliasing), median(cpu), median(wall), startup);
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
