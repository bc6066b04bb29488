// Writes a few frames per tool from a sweep of hand poses, for a person to
// look at: tipflow_sim_render_demo [output-dir] [background: video|procedural|none]
#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tipflow/camera/hand_sweep.hpp"
#include "tipflow/camera/sim_renderer.hpp"
#include "tipflow/camera/tools.hpp"

int main(int argc, char** argv) {
  namespace cam = tipflow::camera;
  const std::filesystem::path dir = argc > 1 ? argv[1] : "sim_render_demo";
  try {
    std::filesystem::create_directories(dir);
    for (const std::string& name : cam::tool_names()) {
      cam::RenderConfig config;
      config.tool = name;
      config.background_max_frames = 120;
      if (argc > 2) config.background = cam::parse_background_mode(argv[2]);
      cam::SimRenderer renderer(config);
      for (int k = 0; k < 4; ++k) {
        const double t = 2.7 * k;
        const cam::RenderOutput out = renderer.render({cam::hand_sweep_pose(t), std::nullopt, t});
        const std::string file = (dir / (name + "_" + std::to_string(k) + ".png")).string();
        cv::imwrite(file, out.bgr);
        std::cout << file << "  tip (" << out.tip_px.x() << ", " << out.tip_px.y() << ") r "
                  << out.tip_radius_px << " px" << (out.tip_visible ? "" : "  hidden") << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
