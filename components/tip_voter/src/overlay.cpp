#include <tipflow/tip_voter/overlay.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace tipflow::tip_voter {

void draw_overlay(cv::Mat& bgr, std::span<const VotingEdge> edges, std::span<const Candidate> candidates) {
  if (bgr.type() != CV_8UC3) throw TipVoterError("draw_overlay needs a CV_8UC3 image");
  float max_w = 0.0f;
  for (const auto& e : edges) max_w = std::max(max_w, e.weight);
  cv::Mat colour_index(1, 1, CV_8U), colour;
  for (const auto& e : edges) {
    colour_index.at<std::uint8_t>(0) = static_cast<std::uint8_t>(max_w > 0 ? 255.0f * e.weight / max_w : 0.0f);
    cv::applyColorMap(colour_index, colour, cv::COLORMAP_JET);
    const cv::Vec3b c = colour.at<cv::Vec3b>(0);
    const cv::Point p(static_cast<int>(std::lround(e.x)), static_cast<int>(std::lround(e.y)));
    if (p.inside(cv::Rect(0, 0, bgr.cols, bgr.rows))) bgr.at<cv::Vec3b>(p) = c;
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto& c = candidates[i];
    const cv::Point p(static_cast<int>(std::lround(c.u)), static_cast<int>(std::lround(c.v)));
    const cv::Scalar colour = i == 0 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 255, 255);
    cv::drawMarker(bgr, p, colour, cv::MARKER_CROSS, i == 0 ? 9 : 6, 1);
    if (i == 0 && c.scale > 0) cv::circle(bgr, p, static_cast<int>(std::lround(c.scale)), colour, 1, cv::LINE_AA);
  }
}

}  // namespace tipflow::tip_voter
