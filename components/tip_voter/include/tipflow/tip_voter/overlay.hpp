#pragma once

#include <tipflow/tip_voter/types.hpp>

#include <opencv2/core.hpp>

#include <span>

namespace tipflow::tip_voter {

// A debug picture like the paper's Figure 9, drawn onto `bgr` (CV_8UC3): each
// edge as a dot coloured by its weight (dark blue = none, through green, to
// red = the frame's largest), every candidate as a small cross, and the first
// candidate as a circle of its scale (a cross only, when it has none).
void draw_overlay(cv::Mat& bgr, std::span<const VotingEdge> edges, std::span<const Candidate> candidates);

}  // namespace tipflow::tip_voter
