#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace tipflow::edge_motion {

struct EdgePoint {
  int x;
  int y;
  float theta;  // along the edge, in [-pi/2, pi/2]
};

// Images detect_edges writes, kept by the caller so that frames after the first allocate nothing.
struct EdgeBuffers {
  cv::Mat dx, dy, map;
};

// Canny edges of `gray` at least `border` px from the image sides, evenly subsampled in raster
// order down to params.max_edges. Returns the number of Canny edge pixels before any removal.
int detect_edges(const cv::Mat& gray, const Params& params, int border, EdgeBuffers& buffers,
                 std::vector<EdgePoint>& edges);

}  // namespace tipflow::edge_motion
