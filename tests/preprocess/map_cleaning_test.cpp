// Tests of reasonnavi/preprocess/map_cleaning.hpp on small synthetic SLAM-like grids: rays and
// specks removed, clutter ignored, dotted walls completed without closing doors, bad maps
// refused with what was removed; and of the pipeline's "every room holds a node" rule.
#include "reasonnavi/preprocess/map_cleaning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "reasonnavi/preprocess/pipeline.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace reasonnavi::preprocess {
namespace {

constexpr double kRes = 0.05;

OccupancyGrid Filled(int rows, int cols, CellState state) {
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = rows, .cols = cols, .resolution_m = kRes, .origin = {0, 0}};
  grid.cells.assign(grid.frame.size(), state);
  return grid;
}

void Box(OccupancyGrid& grid, int r0, int c0, int r1, int c1, CellState state) {
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) grid.cells[grid.frame.Index({r, c})] = state;
  }
}

CleaningChange ChangeAt(const MapCleaning& cleaning, int r, int c) {
  return static_cast<CleaningChange>(
      cleaning.changes
          .data[static_cast<std::size_t>(r) * static_cast<std::size_t>(cleaning.changes.cols) +
                static_cast<std::size_t>(c)]);
}

// A walled 6 m x 4 m room (rows 20..100, cols 20..140) in unknown space.
OccupancyGrid WalledRoom() {
  OccupancyGrid grid = Filled(120, 160, CellState::kUnknown);
  Box(grid, 18, 18, 102, 142, CellState::kOccupied);
  Box(grid, 20, 20, 100, 140, CellState::kFree);
  return grid;
}

TEST(MapCleaning, RaysThroughAWindowAreRemovedAndTheRoomStays) {
  OccupancyGrid grid = WalledRoom();
  // A 1 m window in the top wall and a fan of one-cell rays beyond it into unknown space.
  Box(grid, 18, 70, 20, 90, CellState::kFree);
  for (int ray = -4; ray <= 4; ++ray) {
    for (int step = 1; step < 18; ++step) {
      const int r = 18 - step;
      const int c = 80 + static_cast<int>(std::lround(ray * 0.8 * step / 4.0));
      grid.cells[grid.frame.Index({r, c})] = CellState::kFree;
    }
  }
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value()) << cleaning.error().message;
  EXPECT_EQ(ChangeAt(*cleaning, 5, 80), CleaningChange::kFreeRemoved);
  EXPECT_EQ(cleaning->grid.at({5, 80}), CellState::kUnknown);
  EXPECT_EQ(ChangeAt(*cleaning, 60, 80), CleaningChange::kNone);
  EXPECT_EQ(cleaning->grid.at({60, 80}), CellState::kFree);
  EXPECT_GT(cleaning->summary.free_removed_cells, 50);
  // The room's rim along its walls is kept (reattached), not removed.
  EXPECT_EQ(cleaning->grid.at({20, 30}), CellState::kFree);

  auto seg = SegmentRooms(cleaning->grid);
  ASSERT_TRUE(seg.has_value());
  EXPECT_EQ(seg->room_count, 1);
}

TEST(MapCleaning, ClutterBecomesFreeAndAFreeStandingWallStays) {
  OccupancyGrid grid = WalledRoom();
  Box(grid, 40, 40, 48, 52, CellState::kOccupied);    // A 0.4 x 0.6 m table.
  Box(grid, 70, 100, 71, 101, CellState::kOccupied);  // A scan speck.
  Box(grid, 30, 120, 90, 122, CellState::kOccupied);  // A 3 m free-standing wall, 0.1 m thick.
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value()) << cleaning.error().message;
  EXPECT_EQ(ChangeAt(*cleaning, 44, 45), CleaningChange::kClutterRemoved);
  EXPECT_EQ(cleaning->grid.at({44, 45}), CellState::kFree);
  EXPECT_EQ(cleaning->grid.at({70, 100}), CellState::kFree);
  EXPECT_EQ(cleaning->grid.at({60, 121}), CellState::kOccupied);
  EXPECT_EQ(cleaning->summary.clutter_components, 2);
}

// Two 4 m x 4 m rooms side by side; the wall between them (cols 99..101) is seen as dots
// 0.2 m long with 0.15 m gaps, except for a 0.9 m door (rows 55..73).
OccupancyGrid DottedWallRooms() {
  OccupancyGrid grid = Filled(120, 200, CellState::kUnknown);
  Box(grid, 18, 18, 102, 182, CellState::kOccupied);
  Box(grid, 20, 20, 100, 180, CellState::kFree);
  for (int r = 20; r < 100; r += 7) {
    if (r + 4 > 55 && r < 73) continue;
    Box(grid, r, 99, std::min(r + 4, 100), 101, CellState::kOccupied);
  }
  return grid;
}

TEST(MapCleaning, DottedWallIsCompletedAndTheDoorStaysOpen) {
  const OccupancyGrid grid = DottedWallRooms();
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value()) << cleaning.error().message;
  int added_in_wall = 0;
  for (int r = 20; r < 55; ++r)
    added_in_wall += ChangeAt(*cleaning, r, 100) == CleaningChange::kWallAdded;
  EXPECT_GT(added_in_wall, 5);
  for (int r = 58; r < 70; ++r) {
    EXPECT_EQ(cleaning->grid.at({r, 100}), CellState::kFree) << "door row " << r;
  }
  ASSERT_FALSE(cleaning->summary.wall_directions_deg.empty());
  std::set<long> directions;
  for (double d : cleaning->summary.wall_directions_deg) directions.insert(std::lround(d) % 90);
  EXPECT_TRUE(directions.count(0) == 1) << "axis-aligned walls give 0/90 degrees";

  auto seg = SegmentRooms(cleaning->grid);
  ASSERT_TRUE(seg.has_value());
  EXPECT_EQ(seg->room_count, 2);
}

// The same two rooms with a solid wall between them; the only way into the right room is its
// 0.9 m door (rows 55..73), across which the door leaf was seen as dots 0.1 m long with 0.1 m
// gaps. Completing that dotted line would shut the room off: it stays open, so segmentation
// still finds both rooms; where the rooms also connect elsewhere the dots are closed as before.
TEST(MapCleaning, WallCompletionNeverShutsARoomsOnlyDoor) {
  OccupancyGrid grid = Filled(120, 200, CellState::kUnknown);
  Box(grid, 18, 18, 102, 182, CellState::kOccupied);
  Box(grid, 20, 20, 100, 99, CellState::kFree);
  Box(grid, 20, 101, 100, 180, CellState::kFree);
  Box(grid, 55, 99, 73, 101, CellState::kFree);
  for (int r = 56; r < 72; r += 4) Box(grid, r, 99, r + 2, 101, CellState::kOccupied);
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value()) << cleaning.error().message;
  int open_door_cells = 0;
  for (int r = 55; r < 73; ++r) {
    open_door_cells += cleaning->grid.at({r, 99}) == CellState::kFree &&
                       cleaning->grid.at({r, 100}) == CellState::kFree;
  }
  EXPECT_GT(open_door_cells, 4) << "the door leaf's gaps stay open";
  auto seg = SegmentRooms(cleaning->grid);
  ASSERT_TRUE(seg.has_value());
  EXPECT_EQ(seg->room_count, 2);
  EXPECT_NE(seg->labels.at(60, 60), 0);
  EXPECT_NE(seg->labels.at(60, 140), 0);

  // A second, open door lower down (rows 80..98): the dotted leaf is no longer the only way in
  // and is completed.
  Box(grid, 80, 99, 98, 101, CellState::kFree);
  auto completed = CleanMap(grid);
  ASSERT_TRUE(completed.has_value()) << completed.error().message;
  int added_in_leaf = 0;
  for (int r = 55; r < 73; ++r)
    added_in_leaf += ChangeAt(*completed, r, 100) == CleaningChange::kWallAdded;
  EXPECT_GT(added_in_leaf, 4);
}

// A building of two 4 m x 4 m rooms; the right one was only seen through the 0.9 m door of the
// wall between them, as one ray three cells wide (rows 62..64) across the unknown room. The
// ray's middle row touches no unknown cell, but lies within two cells of it: the whole ray
// joins the room it leads from instead of being removed. Rays outside the building are still
// removed (RaysThroughAWindowAreRemovedAndTheRoomStays).
TEST(MapCleaning, AThreeCellRayIntoARoomSeenFromItsDoorJoinsItsRoom) {
  OccupancyGrid grid = Filled(120, 200, CellState::kUnknown);
  Box(grid, 18, 18, 102, 182, CellState::kOccupied);
  Box(grid, 20, 20, 100, 99, CellState::kFree);
  Box(grid, 20, 101, 100, 180, CellState::kUnknown);
  Box(grid, 55, 99, 73, 101, CellState::kFree);
  Box(grid, 62, 101, 65, 175, CellState::kFree);
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value()) << cleaning.error().message;
  for (int r = 62; r < 65; ++r) {
    EXPECT_EQ(ChangeAt(*cleaning, r, 150), CleaningChange::kThinFree) << "ray row " << r;
  }
  EXPECT_EQ(ChangeAt(*cleaning, 60, 60), CleaningChange::kNone);
}

TEST(MapCleaning, DisabledLeavesTheGridAsItIs) {
  const OccupancyGrid grid = DottedWallRooms();
  MapCleaningConfig config;
  config.enabled = false;
  auto cleaning = CleanMap(grid, config);
  ASSERT_TRUE(cleaning.has_value());
  EXPECT_EQ(cleaning->grid, grid);
  EXPECT_EQ(cleaning->summary.free_removed_cells + cleaning->summary.wall_added_cells, 0);
}

TEST(MapCleaning, AMapOfRaysOnlyIsRefusedNamingWhatWasRemoved) {
  OccupancyGrid grid = Filled(100, 100, CellState::kUnknown);
  for (int c = 0; c < 100; c += 3) Box(grid, 10, c, 90, c + 1, CellState::kFree);
  Box(grid, 50, 50, 51, 51, CellState::kOccupied);
  auto cleaning = CleanMap(grid);
  ASSERT_FALSE(cleaning.has_value());
  EXPECT_EQ(cleaning.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(cleaning.error().message.find("free space no robot reaches"), std::string::npos)
      << cleaning.error().message;
  EXPECT_NE(cleaning.error().message.find("--no-clean"), std::string::npos);
}

TEST(MapCleaning, ValidateNamesTheField) {
  MapCleaningConfig config;
  config.max_wall_gap_m = -1;
  auto status = Validate(config);
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("max_wall_gap_m"), std::string::npos);
  config = {};
  config.max_unknown_fraction = 2;
  EXPECT_NE(Validate(config).error().message.find("max_unknown_fraction"), std::string::npos);
  EXPECT_TRUE(Validate(MapCleaningConfig{}).has_value());
}

TEST(MapCleaning, RenderPaintsEachChange) {
  OccupancyGrid grid = WalledRoom();
  Box(grid, 40, 40, 48, 52, CellState::kOccupied);
  auto cleaning = CleanMap(grid);
  ASSERT_TRUE(cleaning.has_value());
  auto image = RenderCleaning(grid, *cleaning);
  ASSERT_TRUE(image.has_value());
  ASSERT_EQ(image->channels, 3);
  const std::size_t table = 3 * grid.frame.Index({44, 45});
  EXPECT_EQ(image->pixels[table + 2], 255);  // Blue: clutter removed.
  const std::size_t free_cell = 3 * grid.frame.Index({60, 80});
  EXPECT_EQ(image->pixels[free_cell], 255);
  EXPECT_EQ(image->pixels[free_cell + 1], 255);
  MapCleaning wrong = *cleaning;
  wrong.changes = Raster<std::uint8_t>(3, 3, 0);
  EXPECT_FALSE(RenderCleaning(grid, wrong).has_value());
}

// --- Rooms without a node -------------------------------------------------------------------

TEST(AbsorbRooms, MergesIntoTheLongestSharedBoundaryOrUnlabels) {
  // Room 1 (big), room 2 touching room 1 and room 3, room 3 touching only room 2, room 4 alone.
  RoomSegmentation seg;
  seg.room_count = 4;
  seg.labels = LabelImage(10, 20, 0);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 20; ++c) {
      int label = 0;
      if (c < 8)
        label = 1;
      else if (c < 10)
        label = 2;
      else if (c < 12 && r < 5)
        label = 3;
      else if (c >= 15)
        label = 4;
      seg.labels.data[static_cast<std::size_t>(r) * 20 + static_cast<std::size_t>(c)] = label;
    }
  }
  const GridFrame frame{.rows = 10, .cols = 20, .resolution_m = kRes, .origin = {0, 0}};
  auto out = AbsorbRooms(seg, {false, true, false, true}, frame);
  ASSERT_TRUE(out.has_value()) << out.error().message;
  EXPECT_EQ(out->room_count, 2);
  // Room 2 shares 10 cells with room 1 and 5 with room 3: it joins room 1. Room 4 touches none.
  EXPECT_EQ(out->labels.data[9], out->labels.data[0]);
  EXPECT_NE(out->labels.data[10], out->labels.data[0]);
  EXPECT_EQ(out->labels.data[16], 0);
  EXPECT_FALSE(AbsorbRooms(seg, {true}, frame).has_value());
}

// A 6 m x 4 m room whose right wall is drawn as two lines 0.15 m apart with free space between
// them (a sliver a robot does not fit in), joined to the room at one end (merge) and a second
// closed sliver touching no room (left without a room).
FloorPlan SliverPlan() {
  FloorPlan plan;
  plan.grid = Filled(100, 160, CellState::kOccupied);
  Box(plan.grid, 10, 10, 90, 130, CellState::kFree);
  Box(plan.grid, 10, 133, 90, 136, CellState::kFree);  // Sliver between the wall lines...
  Box(plan.grid, 80, 130, 83, 133, CellState::kFree);  // ... opening into the room at its foot.
  Box(plan.grid, 10, 140, 90, 143, CellState::kFree);  // A closed sliver.
  plan.source_kind = MapSourceKind::kImage;
  plan.source_path = "sliver.png";
  return plan;
}

TEST(PipelineRooms, EveryRoomHoldsANodeWithoutCleaning) {
  PreprocessConfig config;
  config.cleaning.enabled = false;
  config.segmentation.min_room_area_m2 = 0.1;  // Keep the slivers as rooms until the node rule.
  auto site = Preprocess(SliverPlan(), config);
  ASSERT_TRUE(site.has_value()) << site.error().message;
  ASSERT_FALSE(site->rooms.empty());
  for (const Room& room : site->rooms) {
    int nodes = 0;
    for (const NavNode& node : site->nodes) nodes += node.room == room.id ? 1 : 0;
    EXPECT_GT(nodes, 0) << "room " << room.id.value;
  }
  const auto label_at = [&](int r, int c) {
    return site->room_labels.data[static_cast<std::size_t>(r) * 160 + static_cast<std::size_t>(c)];
  };
  EXPECT_EQ(label_at(20, 134), label_at(50, 70)) << "the open sliver joins the room";
  EXPECT_EQ(label_at(50, 141), 0) << "the closed sliver has no room";
}

TEST(PipelineRooms, CleaningKeepsLabelsOffRemovedCellsAndSummarisesInNotes) {
  OccupancyGrid grid = WalledRoom();
  Box(grid, 18, 70, 20, 90, CellState::kFree);
  for (int step = 1; step < 18; ++step)
    grid.cells[grid.frame.Index({18 - step, 80})] = CellState::kFree;
  Box(grid, 40, 40, 48, 52, CellState::kOccupied);
  FloorPlan plan;
  plan.grid = grid;
  plan.source_kind = MapSourceKind::kImage;
  plan.source_path = "rays.png";
  auto site = Preprocess(plan);
  ASSERT_TRUE(site.has_value()) << site.error().message;
  EXPECT_EQ(site->rooms.size(), 1U);
  EXPECT_EQ(site->plan.grid, grid) << "the robot's grid is not changed";
  EXPECT_EQ(site->room_labels.data[grid.frame.Index({5, 80})], 0) << "ray cell";
  EXPECT_EQ(site->room_labels.data[grid.frame.Index({44, 45})], 0) << "table cell";
  EXPECT_NE(site->room_labels.data[grid.frame.Index({60, 80})], 0);
  EXPECT_NE(site->plan.notes.find("map cleaning"), std::string::npos) << site->plan.notes;
  for (const NavNode& node : site->nodes) {
    const auto cell = grid.frame.WorldToCell(node.position);
    ASSERT_TRUE(cell.has_value());
    EXPECT_GE(cell->row, 18) << "no node in the ray fan";
  }
}

}  // namespace
}  // namespace reasonnavi::preprocess
