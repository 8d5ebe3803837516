#include "reasonnavi/core/grid.hpp"

#include <gtest/gtest.h>

namespace reasonnavi {
namespace {

const GridFrame kFrame{.rows = 10, .cols = 20, .resolution_m = 0.5, .origin = {-2.0, 1.0}};

TEST(GridFrame, CellCenterFollowsMapServerConvention) {
  // Bottom-left cell (row rows-1, col 0) has its centre half a cell from the origin.
  const Point2 bl = kFrame.CellCenter({.row = 9, .col = 0});
  EXPECT_DOUBLE_EQ(bl.x, -1.75);
  EXPECT_DOUBLE_EQ(bl.y, 1.25);
  const Point2 tl = kFrame.CellCenter({.row = 0, .col = 0});
  EXPECT_DOUBLE_EQ(tl.y, 1.0 + 9.5 * 0.5);
}

TEST(GridFrame, WorldToCellInvertsCellCenter) {
  for (int r = 0; r < kFrame.rows; ++r) {
    for (int c = 0; c < kFrame.cols; ++c) {
      const auto cell = kFrame.WorldToCell(kFrame.CellCenter({.row = r, .col = c}));
      ASSERT_TRUE(cell.has_value());
      EXPECT_EQ(*cell, (Cell{.row = r, .col = c}));
    }
  }
}

TEST(GridFrame, WorldToCellReturnsNulloptOutsideMap) {
  EXPECT_FALSE(kFrame.WorldToCell({-2.01, 2.0}).has_value());
  EXPECT_FALSE(kFrame.WorldToCell({0.0, 0.99}).has_value());
  EXPECT_FALSE(kFrame.WorldToCell({8.0, 2.0}).has_value());  // x = origin + width: outside.
  EXPECT_FALSE(kFrame.WorldToCell({0.0, 6.0}).has_value());  // y = origin + height: outside.
  EXPECT_TRUE(kFrame.WorldToCell({-2.0, 1.0}).has_value());  // The origin corner is inside.
}

TEST(GridFrame, ImageTransformMatchesImageToWorld) {
  const Affine2 t = kFrame.ImageToWorldTransform();
  const Point2 uv{3.25, 7.5};
  const Point2 a = t.Apply(uv);
  const Point2 b = kFrame.ImageToWorld(uv);
  EXPECT_DOUBLE_EQ(a.x, b.x);
  EXPECT_DOUBLE_EQ(a.y, b.y);
  const Point2 back = kFrame.WorldToImage(b);
  EXPECT_NEAR(back.x, uv.x, 1e-12);
  EXPECT_NEAR(back.y, uv.y, 1e-12);
}

TEST(GridFrame, ValidateNamesTheBadField) {
  GridFrame bad = kFrame;
  bad.resolution_m = 0.0;
  const Status s = Validate(bad);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("resolution_m"), std::string::npos);
}

TEST(OccupancyGrid, ValidateRejectsWrongCellCount) {
  OccupancyGrid grid{.frame = kFrame, .cells = std::vector<CellState>(3, CellState::kFree)};
  EXPECT_FALSE(Validate(grid).has_value());
  grid.cells.resize(kFrame.size(), CellState::kFree);
  EXPECT_TRUE(Validate(grid).has_value());
}

}  // namespace
}  // namespace reasonnavi
