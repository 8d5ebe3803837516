// Tests for SegmentRooms on small synthetic maps drawn here, plus the IPA benchmark as an
// integration test (../shared/data/room_segmentation).

#include "reasonnavi/preprocess/room_segmentation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/image_io.hpp"
#include "room_test_maps.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

using testmaps::Canvas;

int CountFreeUnlabelled(const OccupancyGrid& grid, const RoomSegmentation& seg) {
  int n = 0;
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    if (grid.cells[i] == CellState::kFree && seg.labels.data[i] == 0) ++n;
  }
  return n;
}

int LabelAt(const RoomSegmentation& seg, int row, int col) { return seg.labels.at(row, col); }

TEST(SegmentRooms, TwoRoomsJoinedByADoorGiveTwoRooms) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
  EXPECT_NE(LabelAt(*seg, 50, 50), LabelAt(*seg, 50, 150));
  EXPECT_GT(LabelAt(*seg, 50, 50), 0);
  // One door, across the opening at x = 5 m, about 0.9 m long.
  ASSERT_EQ(seg->doors.size(), 1U);
  const Segment2& door = seg->doors[0];
  EXPECT_NEAR(0.5 * (door.a.x + door.b.x), 5.0, 0.1);
  EXPECT_NEAR(door.length(), 0.9, 0.15);
}

TEST(SegmentRooms, LShapedRoomIsOneRoom) {
  const OccupancyGrid grid = testmaps::LShape();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 1);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
  EXPECT_TRUE(seg->doors.empty());
}

TEST(SegmentRooms, CorridorWithFourRoomsGivesFiveRooms) {
  const OccupancyGrid grid = testmaps::CorridorWithRooms();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 5);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
  // Each room's centre carries a different label; the corridor has its own.
  std::set<int> labels;
  for (int k = 0; k < 4; ++k) labels.insert(LabelAt(*seg, 40, 40 + 80 * k));
  labels.insert(LabelAt(*seg, 100, 160));
  EXPECT_EQ(labels.size(), 5U);
  EXPECT_EQ(labels.count(0), 0U);
  EXPECT_EQ(seg->doors.size(), 4U);
}

TEST(SegmentRooms, SameInputGivesSameLabelsAndTopLeftRoomFirst) {
  const OccupancyGrid grid = testmaps::CorridorWithRooms();
  for (SegmentationMethod method : {SegmentationMethod::kAdaptive, SegmentationMethod::kPaper}) {
    RoomSegmentationConfig config;
    config.method = method;
    auto a = SegmentRooms(grid, config);
    auto b = SegmentRooms(grid, config);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->labels, b->labels);
    EXPECT_EQ(a->doors, b->doors);
    // The first labelled cell in row-major order is room 1, and labels appear in order.
    int next = 1;
    for (std::int32_t v : a->labels.data) {
      if (v == 0) continue;
      ASSERT_LE(v, next);
      if (v == next) ++next;
    }
    EXPECT_EQ(next - 1, a->room_count);
  }
}

// A 2 m wide, 12 m long corridor narrowed to 1.3 m in its middle by two cabinets against its
// walls: one room (the neck is wider than half the corridor), two without the opening rule; a
// 0.9 m door between two square rooms splits them either way.
TEST(SegmentRooms, CorridorNarrowedByFurnitureIsOneRoom) {
  Canvas canvas(48, 248);
  canvas.Free(2, 2, 40, 240);
  canvas.Wall(2, 110, 7, 30);   // Cabinet against the top wall, 0.35 m deep.
  canvas.Wall(35, 110, 7, 30);  // Cabinet against the bottom wall.
  const OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 1);
  RoomSegmentationConfig no_merge;
  no_merge.min_opening_ratio = 0.0;
  auto split = SegmentRooms(grid, no_merge);
  ASSERT_TRUE(split) << ToString(split.error());
  EXPECT_EQ(split->room_count, 2) << "without the opening rule the neck splits the corridor";
  EXPECT_EQ(SegmentRooms(testmaps::TwoRooms())->room_count, 2) << "a door still splits";
}

// A 16 m x 2 m corridor with a 5 m x 2.4 m office off the middle of its long side through a
// 1.4 m opening: the opening is wider than half the office's width, so the opening rule alone
// would merge the two, but an opening in a corridor's side into a much shorter room is an
// office door. The same office at the corridor's end, through the same opening, continues the
// corridor and is merged.
TEST(SegmentRooms, OfficeOffACorridorSideIsNotMergedIntoIt) {
  Canvas side(110, 330);
  side.Free(60, 5, 40, 320);    // Corridor, rows 60..99.
  side.Free(10, 110, 48, 100);  // Office above it, rows 10..57 (a 2-cell wall below).
  side.Free(58, 146, 2, 28);    // The 1.4 m opening.
  auto seg = SegmentRooms(side.Grid());
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_NE(LabelAt(*seg, 30, 160), LabelAt(*seg, 80, 160));
  EXPECT_NE(LabelAt(*seg, 30, 160), 0);

  Canvas end(110, 330);
  end.Free(60, 5, 40, 200);    // Corridor, cols 5..204.
  end.Free(56, 207, 48, 100);  // The office beyond its end (a 2-cell wall between).
  end.Free(66, 205, 28, 2);    // The same 1.4 m opening, in line with the corridor.
  auto merged = SegmentRooms(end.Grid());
  ASSERT_TRUE(merged) << ToString(merged.error());
  EXPECT_EQ(merged->room_count, 1) << "an opening at a corridor's end continues it";
}

// A 6 m x 5 m room with a 2.4 m square alcove behind a 1.5 m wide neck in a 0.1 m wall: the
// alcove's peak clearance (1.2 m) is only 1.6 times the neck's (0.75 m), so the neck is no door
// (the alcove rule asks for 1.7) and the alcove is part of the room, as the parts of a room that
// clutter pinches are. Without the wide-opening merge the flood splits them. Behind a 0.9 m
// door the same alcove is a room of its own (peak ratio 2.7).
OccupancyGrid RoomWithAlcove(int neck_cells) {
  Canvas canvas(110, 180);
  canvas.Free(2, 2, 100, 120);   // The room, cols 2..121.
  canvas.Free(30, 124, 48, 48);  // The alcove, cols 124..171 (a 2-cell wall between).
  canvas.Free(54 - neck_cells / 2, 122, neck_cells, 2);
  return canvas.Grid();
}

TEST(SegmentRooms, AlcoveBehindANeckNearlyAsWideAsItIsPartOfTheRoom) {
  auto merged = SegmentRooms(RoomWithAlcove(30));
  ASSERT_TRUE(merged) << ToString(merged.error());
  EXPECT_EQ(merged->room_count, 1);
  EXPECT_EQ(LabelAt(*merged, 54, 60), LabelAt(*merged, 54, 150));
  RoomSegmentationConfig no_merge;
  no_merge.min_opening_ratio = 0.0;
  auto split = SegmentRooms(RoomWithAlcove(30), no_merge);
  ASSERT_TRUE(split) << ToString(split.error());
  EXPECT_EQ(split->room_count, 2) << "without the merge the flood takes the wide neck for a door";
  auto door = SegmentRooms(RoomWithAlcove(18));
  ASSERT_TRUE(door) << ToString(door.error());
  EXPECT_EQ(door->room_count, 2) << "a 0.9 m door still splits";
  EXPECT_NE(LabelAt(*door, 54, 60), LabelAt(*door, 54, 150));
}

// An 8 m x 4 m room across which a row of cabinets (0.1 m thick pieces, too thin to be taken
// for furniture) leaves gaps of 0.5 m: with four gaps the two halves meet along a front four
// times the widest gap and are one room; through a single gap (a door) they are two rooms, and
// without the wide-opening merge the four gaps split the room as well.
OccupancyGrid RoomWithCabinetRow(int gaps) {
  Canvas canvas(84, 164);
  canvas.Free(2, 2, 80, 160);
  canvas.Wall(2, 81, 80, 2);
  for (int k = 0; k < gaps; ++k) canvas.Free(10 + 20 * k, 81, 10, 2);
  return canvas.Grid();
}

TEST(SegmentRooms, RoomSplitByARowOfCabinetsWithGapsIsOneRoom) {
  auto merged = SegmentRooms(RoomWithCabinetRow(4));
  ASSERT_TRUE(merged) << ToString(merged.error());
  EXPECT_EQ(merged->room_count, 1);
  RoomSegmentationConfig no_merge;
  no_merge.min_opening_ratio = 0.0;
  auto split = SegmentRooms(RoomWithCabinetRow(4), no_merge);
  ASSERT_TRUE(split) << ToString(split.error());
  EXPECT_EQ(split->room_count, 2) << "without the merge the flood keeps the halves apart";
  auto door = SegmentRooms(RoomWithCabinetRow(1));
  ASSERT_TRUE(door) << ToString(door.error());
  EXPECT_EQ(door->room_count, 2) << "a single 0.5 m gap is a door";
  EXPECT_NE(LabelAt(*door, 40, 40), LabelAt(*door, 40, 120));
}

TEST(SegmentRooms, PaperMethodLabelsEveryFreeCell) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  RoomSegmentationConfig config;
  config.method = SegmentationMethod::kPaper;
  auto seg = SegmentRooms(grid, config);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_GE(seg->room_count, 1);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
}

TEST(SegmentRooms, PaperMethodSplitsTwoSquareRoomsAtTheDoor) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  RoomSegmentationConfig config;
  config.method = SegmentationMethod::kPaper;
  auto seg = SegmentRooms(grid, config);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_NE(LabelAt(*seg, 50, 50), LabelAt(*seg, 50, 150));
}

TEST(SegmentRooms, TinyIsolatedSpeckStaysUnlabelled) {
  Canvas canvas(100, 200);
  canvas.Room(0, 0, 100, 100);
  canvas.Free(50, 150, 2, 2);  // 4 cells = 0.01 m^2 < min_component_area_m2.
  const OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 1);
  EXPECT_EQ(LabelAt(*seg, 50, 150), 0);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 4);
}

TEST(SegmentRooms, SmallFreeIslandsInUnknownSpaceGiveNoRooms) {
  // SLAM speckle: free islands above min_component_area_m2 but below min_room_area_m2 that
  // touch no room (unknown around them) stay 0; an island of room size stays a room.
  Canvas canvas(200, 300, CellState::kUnknown);
  canvas.Free(10, 10, 80, 80);    // 16 m^2 room.
  canvas.Free(20, 150, 10, 10);   // 0.25 m^2 island.
  canvas.Free(50, 150, 20, 20);   // 1 m^2 island.
  canvas.Free(120, 20, 5, 30);    // 0.375 m^2 strip.
  canvas.Free(110, 150, 40, 40);  // 4 m^2 island: a room.
  const OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_GT(LabelAt(*seg, 50, 50), 0);
  EXPECT_GT(LabelAt(*seg, 130, 170), 0);
  EXPECT_NE(LabelAt(*seg, 50, 50), LabelAt(*seg, 130, 170));
  EXPECT_EQ(LabelAt(*seg, 25, 155), 0);
  EXPECT_EQ(LabelAt(*seg, 60, 160), 0);
  EXPECT_EQ(LabelAt(*seg, 122, 35), 0);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 100 + 400 + 150);
}

TEST(SegmentRooms, SmallWalledClosetWithoutDoorStaysARoom) {
  Canvas canvas(100, 200);       // Walls everywhere else.
  canvas.Free(10, 10, 80, 80);   // 16 m^2 room.
  canvas.Free(30, 130, 20, 20);  // 1 m^2 closet enclosed by walls: not speckle.
  const OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_GT(LabelAt(*seg, 40, 140), 0);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
}

TEST(SegmentRooms, MapWithOnlyOneSmallRoomStillGivesThatRoom) {
  Canvas canvas(40, 40, CellState::kUnknown);
  canvas.Free(5, 5, 20, 20);  // 1 m^2 < min_room_area_m2, but the only region.
  const OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg) << ToString(seg.error());
  EXPECT_EQ(seg->room_count, 1);
  EXPECT_EQ(CountFreeUnlabelled(grid, *seg), 0);
}

TEST(SegmentRooms, UnknownCellsAreNotFree) {
  Canvas canvas(100, 100, CellState::kUnknown);
  canvas.Free(10, 10, 80, 80);
  canvas.Wall(10, 50, 80, 2);
  OccupancyGrid grid = canvas.Grid();
  auto seg = SegmentRooms(grid);
  ASSERT_TRUE(seg);
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    if (grid.cells[i] != CellState::kFree) {
      EXPECT_EQ(seg->labels.data[i], 0) << i;
    }
  }
}

TEST(SegmentRooms, AllWallMapIsFailedPrecondition) {
  Canvas canvas(50, 50, CellState::kOccupied);
  auto seg = SegmentRooms(canvas.Grid());
  ASSERT_FALSE(seg);
  EXPECT_EQ(seg.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(seg.error().message.find("no free cells"), std::string::npos) << seg.error().message;
}

TEST(SegmentRooms, AllUnknownMapIsFailedPrecondition) {
  Canvas canvas(50, 50, CellState::kUnknown);
  auto seg = SegmentRooms(canvas.Grid());
  ASSERT_FALSE(seg);
  EXPECT_EQ(seg.error().code, ErrorCode::kFailedPrecondition);
}

TEST(SegmentRooms, OnlySpecksIsFailedPrecondition) {
  Canvas canvas(50, 50, CellState::kOccupied);
  canvas.Free(10, 10, 2, 2);
  auto seg = SegmentRooms(canvas.Grid());
  ASSERT_FALSE(seg);
  EXPECT_EQ(seg.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(seg.error().message.find("min_component_area_m2"), std::string::npos);
}

TEST(SegmentRooms, InvalidGridIsInvalidArgument) {
  OccupancyGrid grid = testmaps::TwoRooms();
  grid.cells.pop_back();
  auto seg = SegmentRooms(grid);
  ASSERT_FALSE(seg);
  EXPECT_EQ(seg.error().code, ErrorCode::kInvalidArgument);
}

TEST(SegmentRooms, BadConfigIsInvalidArgumentNamingTheField) {
  const OccupancyGrid grid = testmaps::TwoRooms();
  struct Case {
    const char* field;
    void (*apply)(RoomSegmentationConfig&);
  };
  const Case cases[] = {
      {"min_room_area_m2", [](RoomSegmentationConfig& c) { c.min_room_area_m2 = -1.0; }},
      {"max_door_width_m", [](RoomSegmentationConfig& c) { c.max_door_width_m = 0.0; }},
      {"min_peak_ratio", [](RoomSegmentationConfig& c) { c.min_peak_ratio = 0.5; }},
      {"wall_closing_radius_m", [](RoomSegmentationConfig& c) { c.wall_closing_radius_m = 5.0; }},
      {"paper_blur_sigma_m",
       [](RoomSegmentationConfig& c) { c.paper_blur_sigma_m = std::nan(""); }},
      {"method", [](RoomSegmentationConfig& c) { c.method = static_cast<SegmentationMethod>(7); }},
  };
  for (const Case& c : cases) {
    RoomSegmentationConfig config;
    c.apply(config);
    const Status v = Validate(config);
    ASSERT_FALSE(v) << c.field;
    EXPECT_EQ(v.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(v.error().message.find(c.field), std::string::npos) << v.error().message;
    auto seg = SegmentRooms(grid, config);
    ASSERT_FALSE(seg);
    EXPECT_EQ(seg.error().code, ErrorCode::kInvalidArgument);
  }
  EXPECT_TRUE(Validate(RoomSegmentationConfig{}));
}

// ---------------------------------------------------------------------------------------------
// Integration: the IPA benchmark (Bormann et al., ICRA 2016), scored as in
// docs/reference/room_segmentation.md §2. bench/ipa_segmentation.cpp reports the full table.

struct IpaScores {
  double recall = 0.0;     // Mean over GT rooms of max overlap / |G|.
  double precision = 0.0;  // Mean over segments (> 100 px) of max overlap / |S|.
};

Raster<std::uint8_t> Grey(const Image& image) {
  Raster<std::uint8_t> out(image.height, image.width);
  for (std::size_t i = 0; i < out.data.size(); ++i) {
    out.data[i] = image.pixels[i * static_cast<std::size_t>(image.channels)];
  }
  return out;
}

// Connected components of pixels > 250 (8-connected), > 100 px: the IPA GT rule.
LabelImage GroundTruth(const Raster<std::uint8_t>& gt, int& count) {
  LabelImage labels(gt.rows, gt.cols, 0);
  count = 0;
  std::int32_t next = 0;
  std::vector<Cell> stack;
  for (int r = 0; r < gt.rows; ++r) {
    for (int c = 0; c < gt.cols; ++c) {
      if (gt.at(r, c) <= 250 || labels.at(r, c) != 0) continue;
      ++next;
      std::vector<Cell> region;
      stack.push_back({r, c});
      labels.at(r, c) = next;
      while (!stack.empty()) {
        const Cell p = stack.back();
        stack.pop_back();
        region.push_back(p);
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const Cell q{p.row + dr, p.col + dc};
            if (!gt.Contains(q) || gt.at(q) <= 250 || labels.at(q) != 0) continue;
            labels.at(q) = next;
            stack.push_back(q);
          }
        }
      }
      if (region.size() <= 100) {
        for (const Cell& p : region) labels.at(p) = -1;
      }
    }
  }
  // Renumber the kept regions densely.
  std::map<std::int32_t, std::int32_t> remap;
  for (auto& v : labels.data) {
    if (v <= 0) {
      v = 0;
      continue;
    }
    auto [it, inserted] = remap.try_emplace(v, static_cast<std::int32_t>(remap.size()) + 1);
    v = it->second;
  }
  count = static_cast<int>(remap.size());
  return labels;
}

// Measured with the default config: 98.5 / 95.1 without and 92.2 / 95.1 % with furniture
// (bench/ipa_segmentation.cpp). The bounds are those minus about one percentage point, so that
// a regression fails; all lie above the published distance method (96.9 / 88.4, 76.1 / 88.4).
constexpr double kIpaMinRecall = 0.975;
constexpr double kIpaMinPrecision = 0.94;
constexpr double kIpaMinRecallFurnished = 0.91;
constexpr double kIpaMinPrecisionFurnished = 0.94;

IpaScores Score(const LabelImage& gt, int gt_count, const LabelImage& seg, int seg_count) {
  std::map<std::pair<int, int>, std::int64_t> overlap;
  std::vector<std::int64_t> gt_size(static_cast<std::size_t>(gt_count) + 1, 0);
  std::vector<std::int64_t> seg_size(static_cast<std::size_t>(seg_count) + 1, 0);
  for (std::size_t i = 0; i < gt.data.size(); ++i) {
    const int g = gt.data[i];
    const int s = seg.data[i];
    if (g > 0) ++gt_size[static_cast<std::size_t>(g)];
    if (s > 0) ++seg_size[static_cast<std::size_t>(s)];
    if (g > 0 && s > 0) ++overlap[{s, g}];
  }
  std::vector<std::int64_t> best_seg(seg_size.size(), 0);
  std::vector<std::int64_t> best_gt(gt_size.size(), 0);
  for (const auto& [key, o] : overlap) {
    if (seg_size[static_cast<std::size_t>(key.first)] <= 100) continue;
    best_seg[static_cast<std::size_t>(key.first)] =
        std::max(best_seg[static_cast<std::size_t>(key.first)], o);
    best_gt[static_cast<std::size_t>(key.second)] =
        std::max(best_gt[static_cast<std::size_t>(key.second)], o);
  }
  IpaScores s;
  int segs = 0;
  for (std::size_t i = 1; i < seg_size.size(); ++i) {
    if (seg_size[i] <= 100) continue;
    ++segs;
    s.precision += static_cast<double>(best_seg[i]) / static_cast<double>(seg_size[i]);
  }
  for (std::size_t j = 1; j < gt_size.size(); ++j) {
    s.recall += static_cast<double>(best_gt[j]) / static_cast<double>(gt_size[j]);
  }
  s.precision /= std::max(segs, 1);
  s.recall /= std::max(gt_count, 1);
  return s;
}

TEST(SegmentRoomsIntegration, AdaptiveBeatsPublishedDistanceSegmentationOnIpaMaps) {
  RN_REQUIRE_SHARED_DATA("room_segmentation");
  const auto root = testing::SharedDataDir() / "room_segmentation";
  const std::vector<std::string> maps = {
      "lab_ipa",   "lab_c_scan",       "Freiburg52_scan", "Freiburg79_scan", "lab_b_scan",
      "lab_intel", "Freiburg101_scan", "lab_d_scan",      "lab_f_scan",      "lab_a_scan",
      "NLB",       "office_a",         "office_b",        "office_c",        "office_d",
      "office_e",  "office_f",         "office_g",        "office_h",        "office_i"};
  IpaScores mean[2];
  for (const std::string& name : maps) {
    auto gt_image = ReadImageFile(root / "gt" / (name + "_gt.png"));
    ASSERT_TRUE(gt_image) << ToString(gt_image.error());
    int gt_count = 0;
    const LabelImage gt = GroundTruth(Grey(*gt_image), gt_count);
    for (int furnished = 0; furnished < 2; ++furnished) {
      const auto path = furnished ? root / "maps_furnished" / (name + "_furnitures.png")
                                  : root / "maps" / (name + ".png");
      auto image = ReadImageFile(path);
      ASSERT_TRUE(image) << ToString(image.error());
      const Raster<std::uint8_t> grey = Grey(*image);
      OccupancyGrid grid;
      grid.frame = GridFrame{.rows = grey.rows, .cols = grey.cols, .resolution_m = 0.05};
      grid.cells.resize(grid.frame.size());
      for (std::size_t i = 0; i < grey.data.size(); ++i) {
        grid.cells[i] = grey.data[i] >= 250 ? CellState::kFree : CellState::kOccupied;
      }
      auto seg = SegmentRooms(grid);
      ASSERT_TRUE(seg) << name << ": " << ToString(seg.error());
      const IpaScores s = Score(gt, gt_count, seg->labels, seg->room_count);
      mean[furnished].recall += s.recall / static_cast<double>(maps.size());
      mean[furnished].precision += s.precision / static_cast<double>(maps.size());
    }
  }
  // Published distance segmentation (Bormann 2016): 96.9 / 88.4 and 76.1 / 88.4 (%). The
  // bounds below are the figures measured with the default config minus a small margin.
  EXPECT_GT(mean[0].recall, kIpaMinRecall) << "without furniture";
  EXPECT_GT(mean[0].precision, kIpaMinPrecision) << "without furniture";
  EXPECT_GT(mean[1].recall, kIpaMinRecallFurnished) << "with furniture";
  EXPECT_GT(mean[1].precision, kIpaMinPrecisionFurnished) << "with furniture";
  std::cout << "IPA adaptive: no furniture R " << 100 * mean[0].recall << " P "
            << 100 * mean[0].precision << "; furnished R " << 100 * mean[1].recall << " P "
            << 100 * mean[1].precision << "\n";
}

}  // namespace
}  // namespace reasonnavi::preprocess
