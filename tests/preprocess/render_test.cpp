// Tests of reasonnavi/preprocess/render.hpp on a synthetic three-room site: sizes within the
// limits, glyph height, label boxes clear of each other and of every node marker, transforms,
// and the candidate markers of the ensemble discriminator.
#include "reasonnavi/preprocess/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/node_sampling.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

// 12 m x 8 m at 0.05 m: room 1 left (6 x 8 m), room 2 top right, room 3 bottom right, doors.
SiteMap ThreeRoomSite(double res = 0.05) {
  SiteMap site;
  site.name = "synthetic";
  const int rows = static_cast<int>(std::lround(8.0 / res));
  const int cols = static_cast<int>(std::lround(12.0 / res));
  OccupancyGrid& grid = site.plan.grid;
  grid.frame = GridFrame{.rows = rows, .cols = cols, .resolution_m = res, .origin = {10.0, -3.0}};
  grid.cells.assign(grid.frame.size(), CellState::kFree);
  const int wall_c = cols / 2;
  const int wall_r = rows / 2;
  auto set = [&](int r, int c) { grid.cells[grid.frame.Index({r, c})] = CellState::kOccupied; };
  const int door = static_cast<int>(std::lround(0.9 / res));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (r < 2 || c < 2 || r >= rows - 2 || c >= cols - 2) set(r, c);
      const bool door_v = (r > wall_r / 2 && r < wall_r / 2 + door) ||
                          (r > wall_r + wall_r / 2 && r < wall_r + wall_r / 2 + door);
      if ((c == wall_c || c == wall_c + 1) && !door_v) set(r, c);
      if (c > wall_c && (r == wall_r || r == wall_r + 1) &&
          !(c > cols - 2 * door && c < cols - door)) {
        set(r, c);
      }
    }
  }
  site.room_labels = LabelImage(rows, cols, 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (grid.at({r, c}) != CellState::kFree) continue;
      site.room_labels.at(r, c) = c < wall_c ? 1 : (r < wall_r ? 2 : 3);
    }
  }
  const Box2 b = grid.frame.WorldBounds();
  const double x_mid = b.min.x + 6.0, y_mid = b.min.y + 4.0;
  auto rect = [](double x0, double y0, double x1, double y1) {
    return PolygonWithHoles2{.outer = {.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}};
  };
  const double t = 0.1;
  site.rooms = {
      Room{.id = RoomId{0},
           .number = 1,
           .name = "LIVING",
           .polygon = rect(b.min.x + t, b.min.y + t, x_mid, b.max.y - t),
           .area_m2 = 45.0},
      Room{.id = RoomId{1},
           .number = 2,
           .name = "BED",
           .polygon = rect(x_mid + t, y_mid + t, b.max.x - t, b.max.y - t),
           .area_m2 = 22.0},
      Room{.id = RoomId{2},
           .number = 3,
           .name = "BATH",
           .polygon = rect(x_mid + t, b.min.y + t, b.max.x - t, y_mid),
           .area_m2 = 22.0},
  };
  for (Room& room : site.rooms) {
    room.centroid = Centroid(room.polygon);
    room.label_point = room.centroid;
  }
  auto nodes = SampleNodes(grid, site.room_labels);
  EXPECT_TRUE(nodes.has_value());
  if (nodes.has_value()) site.nodes = *nodes;
  return site;
}

TEST(Render, FontScaleGivesAtLeastTheRequestedCapHeight) {
  for (int px : {10, 14, 18, 24}) {
    const double scale = FontScaleForCapHeight(px);
    EXPECT_GE(CapHeightPx(scale), px);
    EXPECT_LE(CapHeightPx(scale), px + 3);  // Not needlessly large.
  }
}

TEST(Render, ValidateNamesTheField) {
  RenderConfig config;
  config.crop_long_side_px = 2000;  // Above max_long_side_px.
  auto status = Validate(config);
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("crop_long_side_px"), std::string::npos);
  config = {};
  config.min_glyph_px = 2;
  EXPECT_NE(Validate(config).error().message.find("min_glyph_px"), std::string::npos);
  config = {};
  config.crop_margin_m = -1;
  EXPECT_NE(Validate(config).error().message.find("crop_margin_m"), std::string::npos);
}

void ExpectLabelsClear(const RenderLayout& layout) {
  for (std::size_t i = 0; i < layout.labels.size(); ++i) {
    const PixelBox& a = layout.labels[i].box;
    EXPECT_GE(a.u0, 0.0);
    EXPECT_GE(a.v0, 0.0);
    EXPECT_LE(a.u1, layout.width);
    EXPECT_LE(a.v1, layout.height);
    EXPECT_GE(a.v1 - a.v0, layout.cap_height_px);
    for (std::size_t j = i + 1; j < layout.labels.size(); ++j) {
      EXPECT_FALSE(a.Intersects(layout.labels[j].box))
          << layout.labels[i].text << " overlaps " << layout.labels[j].text;
    }
    for (const Point2& m : layout.markers_px) {
      const double r = layout.marker_radius_px;
      const PixelBox mb{.u0 = m.x - r, .v0 = m.y - r, .u1 = m.x + r, .v1 = m.y + r};
      EXPECT_FALSE(a.Intersects(mb)) << "label " << layout.labels[i].text << " covers a node";
    }
  }
}

TEST(Render, NodeCropLabelsAreLegibleAndCoverNothing) {
  const SiteMap site = ThreeRoomSite();
  ASSERT_FALSE(site.nodes.empty());
  for (const Room& room : site.rooms) {
    auto layout = LayoutRender(site, RenderKind::kRoomNodes, room.id);
    ASSERT_TRUE(layout.has_value()) << ToString(layout.error());
    EXPECT_GE(layout->cap_height_px, 14);
    EXPECT_LE(std::max(layout->width, layout->height), 1568);
    EXPECT_TRUE(layout->unlabelled.empty()) << layout->unlabelled.size() << " unlabelled";
    std::size_t in_room = 0;
    for (const NavNode& n : site.nodes) in_room += n.room == room.id ? 1 : 0;
    EXPECT_EQ(layout->markers_px.size(), in_room);
    EXPECT_EQ(layout->labels.size(), in_room);
    ExpectLabelsClear(*layout);
  }
}

TEST(Render, DenseRoomKeepsLabelsClearAndStaysWithinTheHardLimit) {
  // A 40 m x 30 m hall has ~3000 nodes: too many labels for 1568 px; the ones that cannot be
  // placed are reported, the others still cover nothing.
  SiteMap site;
  OccupancyGrid& grid = site.plan.grid;
  grid.frame = GridFrame{.rows = 300, .cols = 400, .resolution_m = 0.1};
  grid.cells.assign(grid.frame.size(), CellState::kFree);
  site.room_labels = LabelImage(300, 400, 1);
  site.rooms = {Room{.id = RoomId{0},
                     .number = 1,
                     .polygon = {.outer = {.vertices = {{0, 0}, {40, 0}, {40, 30}, {0, 30}}}},
                     .label_point = {20, 15}}};
  site.nodes = *SampleNodes(grid, site.room_labels);
  auto layout = LayoutRender(site, RenderKind::kRoomNodes, RoomId{0});
  ASSERT_TRUE(layout.has_value());
  EXPECT_GT(std::max(layout->width, layout->height), 1024);  // Enlarged ...
  EXPECT_LE(std::max(layout->width, layout->height), 1568);  // ... within the hard limit.
  EXPECT_EQ(layout->markers_px.size(), site.nodes.size());
  EXPECT_EQ(layout->labels.size() + layout->unlabelled.size(), site.nodes.size());
  EXPECT_FALSE(layout->unlabelled.empty());
  ExpectLabelsClear(*layout);
}

TEST(Render, NumberedSubsetOfADenseRoomCoversTheWholeRoom) {
  // 24 m x 18 m, ~1000 nodes: not every label fits, but numbered nodes are spread everywhere.
  SiteMap site;
  OccupancyGrid& grid = site.plan.grid;
  grid.frame = GridFrame{.rows = 180, .cols = 240, .resolution_m = 0.1};
  grid.cells.assign(grid.frame.size(), CellState::kFree);
  site.room_labels = LabelImage(180, 240, 1);
  site.rooms = {Room{.id = RoomId{0},
                     .number = 1,
                     .polygon = {.outer = {.vertices = {{0, 0}, {24, 0}, {24, 18}, {0, 18}}}},
                     .label_point = {12, 9}}};
  site.nodes = *SampleNodes(grid, site.room_labels);
  auto layout = LayoutRender(site, RenderKind::kRoomNodes, RoomId{0});
  ASSERT_TRUE(layout.has_value());
  ExpectLabelsClear(*layout);
  EXPECT_GT(layout->labels.size(), site.nodes.size() / 3);
  int tiles[4][4] = {};
  for (const LabelLayout& l : layout->labels) {
    const int tx = std::min(3, static_cast<int>(4 * l.anchor_px.x / layout->width));
    const int ty = std::min(3, static_cast<int>(4 * l.anchor_px.y / layout->height));
    ++tiles[ty][tx];
  }
  for (const auto& row : tiles) {
    for (int count : row) EXPECT_GE(count, 5);
  }
}

TEST(Render, OverviewLabelsEveryRoomAndMapsPixelsToWorld) {
  const SiteMap site = ThreeRoomSite();
  auto layout = LayoutRender(site, RenderKind::kRoomsOverview, RoomId{});
  ASSERT_TRUE(layout.has_value());
  EXPECT_EQ(std::max(layout->width, layout->height), 1024);
  EXPECT_EQ(layout->labels.size(), 3u);
  ExpectLabelsClear(*layout);
  // The top-left pixel corner is the map's top-left corner; the bottom-right likewise.
  const Box2 b = site.plan.grid.frame.WorldBounds();
  const Point2 tl = layout->pixel_to_world.Apply({0, 0});
  const Point2 br = layout->pixel_to_world.Apply(
      {static_cast<double>(layout->width), static_cast<double>(layout->height)});
  EXPECT_NEAR(tl.x, b.min.x, 1e-9);
  EXPECT_NEAR(tl.y, b.max.y, 1e-9);
  EXPECT_NEAR(br.x, b.max.x, 0.02);
  EXPECT_NEAR(br.y, b.min.y, 0.02);
}

TEST(Render, OverviewRoomNumbersDoNotCoverThePlansText) {
  SiteMap site = ThreeRoomSite();
  // CAD-style names exactly at the rooms' label points.
  for (const Room& room : site.rooms) {
    site.plan.labels.push_back(
        TextLabel{.text = room.name, .position = room.label_point, .height_m = 0.4});
  }
  auto layout = LayoutRender(site, RenderKind::kRoomsOverview, RoomId{});
  ASSERT_TRUE(layout.has_value());
  ASSERT_EQ(layout->labels.size(), 3u);
  const double s = layout->pixel_to_world.m00;  // [m/px]
  for (std::size_t i = 0; i < site.rooms.size(); ++i) {
    const Point2 p = layout->pixel_to_world.Inverse().Apply(site.rooms[i].label_point);
    const double h = 0.4 / s;
    const double w = 0.6 * h * static_cast<double>(site.rooms[i].name.size());
    const PixelBox text{.u0 = p.x - w / 2, .v0 = p.y - h / 2, .u1 = p.x + w / 2, .v1 = p.y + h / 2};
    for (const LabelLayout& label : layout->labels) {
      EXPECT_FALSE(label.box.Intersects(text))
          << "room " << label.text << " covers " << site.rooms[i].name;
    }
  }
}

TEST(Render, RendersHaveTheKindsSizesAndTransformsPromised) {
  const SiteMap site = ThreeRoomSite();
  auto renders = RenderForMllm(site);
  ASSERT_TRUE(renders.has_value()) << ToString(renders.error());
  ASSERT_EQ(renders->size(), 1u + 2u * site.rooms.size());
  EXPECT_EQ((*renders)[0].kind, RenderKind::kRoomsOverview);
  const auto dir = testing::ScratchDir("renders");
  for (std::size_t i = 0; i < renders->size(); ++i) {
    const Render& r = (*renders)[i];
    if (i > 0) {
      EXPECT_EQ(r.kind, i % 2 == 1 ? RenderKind::kRoomCrop : RenderKind::kRoomNodes);
      EXPECT_EQ(r.room.value, static_cast<std::int64_t>((i - 1) / 2));
    }
    auto image = DecodeImage(r.png);
    ASSERT_TRUE(image.has_value());
    EXPECT_EQ(image->width, r.width);
    EXPECT_EQ(image->height, r.height);
    EXPECT_LE(std::max(r.width, r.height), 1568);
    EXPECT_GE(std::max(r.width, r.height), 512);
    // Round trip world -> pixel -> world.
    const Point2 w{15.0, 1.0};
    const Point2 px = r.pixel_to_world.Inverse().Apply(w);
    const Point2 back = r.pixel_to_world.Apply(px);
    EXPECT_NEAR(back.x, w.x, 1e-9);
    EXPECT_NEAR(back.y, w.y, 1e-9);
    std::ofstream(dir / ("render_" + std::to_string(i) + ".png"), std::ios::binary)
        .write(reinterpret_cast<const char*>(r.png.data()),
               static_cast<std::streamsize>(r.png.size()));
  }
  // Crops contain their room: the room's polygon corners map inside the image.
  for (const Room& room : site.rooms) {
    const Render& crop = (*renders)[1 + 2 * static_cast<std::size_t>(room.id.value)];
    for (const Point2& v : room.polygon.outer.vertices) {
      const Point2 px = crop.pixel_to_world.Inverse().Apply(v);
      EXPECT_GE(px.x, 0.0);
      EXPECT_GE(px.y, 0.0);
      EXPECT_LE(px.x, crop.width);
      EXPECT_LE(px.y, crop.height);
    }
  }
  // Deterministic.
  auto again = RenderForMllm(site);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(*renders, *again);
}

TEST(Render, WallPixelsOfTheGridAppearDarkInTheOverview) {
  const SiteMap site = ThreeRoomSite();
  auto renders = RenderForMllm(site);
  ASSERT_TRUE(renders.has_value());
  const Render& overview = (*renders)[0];
  auto image = DecodeImage(overview.png);
  ASSERT_TRUE(image.has_value());
  // A point in the outer wall (0.05 m inside the map's left edge) is dark.
  const Box2 b = site.plan.grid.frame.WorldBounds();
  const Point2 px = overview.pixel_to_world.Inverse().Apply({b.min.x + 0.04, b.min.y + 2.0});
  const auto u = static_cast<std::size_t>(px.x), v = static_cast<std::size_t>(px.y);
  const std::uint8_t g = image->pixels[(v * static_cast<std::size_t>(image->width) + u) * 3 + 1];
  EXPECT_LT(g, 120);
}

TEST(Render, MarkCandidateDrawsBlueOrRedAtTheWorldPoint) {
  const SiteMap site = ThreeRoomSite();
  auto renders = RenderForMllm(site);
  ASSERT_TRUE(renders.has_value());
  const Render& crop = (*renders)[1];
  const Point2 target = site.rooms[0].centroid;
  const Point2 px = crop.pixel_to_world.Inverse().Apply(target);
  const double px_per_m = 1.0 / crop.pixel_to_world.m00;
  const int radius = std::max(12, static_cast<int>(std::lround(0.3 * px_per_m)));
  for (MarkerColor color : {MarkerColor::kBlue, MarkerColor::kRed}) {
    auto marked = MarkCandidate(crop, target, color);
    ASSERT_TRUE(marked.has_value());
    auto image = DecodeImage(*marked);
    ASSERT_TRUE(image.has_value());
    // The ring passes through (u + radius, v).
    const auto u = static_cast<std::size_t>(std::lround(px.x)) + static_cast<std::size_t>(radius);
    const auto v = static_cast<std::size_t>(std::lround(px.y));
    const std::uint8_t* p = &image->pixels[(v * static_cast<std::size_t>(image->width) + u) * 3];
    if (color == MarkerColor::kBlue) {
      EXPECT_GT(p[2], 200);
      EXPECT_LT(p[0], 60);
    } else {
      EXPECT_GT(p[0], 200);
      EXPECT_LT(p[2], 60);
    }
  }
  auto outside = MarkCandidate(crop, {1000.0, 1000.0}, MarkerColor::kBlue);
  ASSERT_FALSE(outside.has_value());
  EXPECT_EQ(outside.error().code, ErrorCode::kInvalidArgument);
}

TEST(Render, OutputIsTheSameForEveryThreadCount) {
  const SiteMap site = ThreeRoomSite();
  RenderConfig one;
  one.threads = 1;
  auto serial = RenderForMllm(site, one);
  ASSERT_TRUE(serial.has_value()) << ToString(serial.error());
  for (int threads : {2, 3, 8}) {
    RenderConfig config;
    config.threads = threads;
    auto parallel = RenderForMllm(site, config);
    ASSERT_TRUE(parallel.has_value()) << ToString(parallel.error());
    EXPECT_EQ(*parallel, *serial) << threads << " threads";
  }
}

TEST(Render, ProgressCountsEveryRenderOnceInOrder) {
  const SiteMap site = ThreeRoomSite();
  RenderConfig config;
  config.threads = 3;
  std::vector<std::size_t> seen;
  std::size_t total_seen = 0;
  auto renders = RenderForMllm(site, config, [&](std::size_t done, std::size_t total) {
    seen.push_back(done);  // Calls are serialised by RenderForMllm.
    total_seen = total;
  });
  ASSERT_TRUE(renders.has_value()) << ToString(renders.error());
  ASSERT_EQ(seen.size(), renders->size());
  EXPECT_EQ(total_seen, renders->size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i + 1);
}

TEST(Render, CropOfAGreyPlanIsAGreyPngAndNodeCropsAreRgb) {
  // The grid-drawn base is grey: plain crops keep one channel, everything drawn in colour has
  // three; the pixel values are those of the RGB rendering either way.
  const SiteMap site = ThreeRoomSite();
  auto renders = RenderForMllm(site);
  ASSERT_TRUE(renders.has_value());
  for (const Render& r : *renders) {
    auto image = DecodeImage(r.png);
    ASSERT_TRUE(image.has_value());
    EXPECT_EQ(image->channels, r.kind == RenderKind::kRoomCrop ? 1 : 3);
  }
  // The same crop of the same plan given as an RGB picture (R = G = B) has the same pixels.
  SiteMap rgb_plan = site;
  Image picture{
      .width = site.plan.grid.frame.cols, .height = site.plan.grid.frame.rows, .channels = 3};
  picture.pixels.resize(picture.size_bytes());
  for (std::size_t i = 0; i < site.plan.grid.cells.size(); ++i) {
    const CellState s = site.plan.grid.cells[i];
    const std::uint8_t v = s == CellState::kFree ? 255 : s == CellState::kOccupied ? 40 : 190;
    for (int ch = 0; ch < 3; ++ch) picture.pixels[3 * i + static_cast<std::size_t>(ch)] = v;
  }
  rgb_plan.plan.plan_png = *EncodePng(picture);
  rgb_plan.plan.plan_pixel_to_world = site.plan.grid.frame.ImageToWorldTransform();
  auto from_rgb = RenderForMllm(rgb_plan);
  ASSERT_TRUE(from_rgb.has_value());
  ASSERT_EQ(from_rgb->size(), renders->size());
  for (std::size_t i = 0; i < renders->size(); ++i) {
    EXPECT_EQ((*from_rgb)[i], (*renders)[i]) << "render " << i;
  }
}

TEST(Render, ValidateRejectsANegativeThreadCount) {
  RenderConfig config;
  config.threads = -1;
  auto status = Validate(config);
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("threads"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::preprocess
