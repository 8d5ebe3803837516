// Small compact obstacle pieces (furniture, pillars, scan specks), shared by map cleaning and
// the adaptive segmentation's seed space. Private to preprocess (cv::Mat in the signature).
#pragma once

#include <opencv2/core.hpp>

namespace reasonnavi::preprocess {

struct CompactObstacles {
  cv::Mat mask;   // CV_8U, 255 on the cells of the pieces found.
  int count = 0;  // Number of pieces.
};

// The 8-connected components of `obstacles` (CV_8U, non-zero = obstacle) that have at most
// `max_cells` cells, do not touch the map border, and are compact: area <= max_elongation *
// half_thickness^2, where the half-thickness is the largest distance from the piece's cells to
// its outside (a 1.75:1 rectangle gives 7). Longer, thinner pieces are walls and are left out.
// max_cells <= 0 finds nothing.
CompactObstacles FindCompactObstacles(const cv::Mat& obstacles, int max_cells,
                                      double max_elongation);

}  // namespace reasonnavi::preprocess
