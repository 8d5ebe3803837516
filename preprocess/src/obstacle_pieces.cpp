// Small compact obstacle pieces. See obstacle_pieces.hpp.

#include "obstacle_pieces.hpp"

#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace reasonnavi::preprocess {

CompactObstacles FindCompactObstacles(const cv::Mat& obstacles, int max_cells,
                                      double max_elongation) {
  CompactObstacles out{.mask = cv::Mat(obstacles.size(), CV_8U, cv::Scalar(0)), .count = 0};
  if (max_cells <= 0) return out;
  cv::Mat cc;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(obstacles, cc, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> compact(static_cast<std::size_t>(n), 0);
  for (int k = 1; k < n; ++k) {
    const cv::Rect box(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                       stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    const bool touches_border = box.x == 0 || box.y == 0 || box.x + box.width == obstacles.cols ||
                                box.y + box.height == obstacles.rows;
    if (touches_border || area > max_cells) continue;
    // The piece with a one-cell margin (inside the map, as it does not touch the border).
    const cv::Mat piece = cc(cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2)) == k;
    cv::Mat inner;
    cv::distanceTransform(piece, inner, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
    double half = 0.0;
    cv::minMaxLoc(inner, nullptr, &half);
    if (area > max_elongation * half * half) continue;
    compact[static_cast<std::size_t>(k)] = 1;
    ++out.count;
  }
  if (out.count == 0) return out;
  for (int r = 0; r < cc.rows; ++r) {
    const int* c = cc.ptr<int>(r);
    auto* m = out.mask.ptr<std::uint8_t>(r);
    for (int col = 0; col < cc.cols; ++col) {
      if (compact[static_cast<std::size_t>(c[col])]) m[col] = 255;
    }
  }
  return out;
}

}  // namespace reasonnavi::preprocess
