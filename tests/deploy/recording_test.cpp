// The recording folder format: the millimetre depth codec, a write/read round trip of every
// field, and bad recordings (a missing image, a bad JSON line, an image of the wrong size, a
// missing key, a bad header), each an error naming the file and line.
#include "reasonnavi/deploy/recording.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/image_io.hpp"
#include "test_data.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;

Observation MakeFrame(int step, bool colour) {
  Observation o;
  o.step = step;
  o.pose = {.x = 1.0 / 3.0 + step, .y = -2.25, .yaw = 0.1 * step};
  o.intrinsics = {.width = 8, .height = 6, .fx = 7.123456789, .fy = 7.123456789, .cx = 4, .cy = 3};
  o.depth = {.width = 8, .height = 6};
  for (int i = 0; i < 48; ++i) o.depth.depth_m.push_back(0.5f + 0.0917f * static_cast<float>(i));
  o.depth.depth_m[5] = std::nanf("");
  if (colour) {
    o.rgb = {.width = 8, .height = 6, .channels = 3};
    for (int i = 0; i < 144; ++i) o.rgb.pixels.push_back(static_cast<std::uint8_t>(i * 7));
  }
  Detection masked{.category = "bed", .x0 = 1, .y0 = 2, .x1 = 4, .y1 = 4, .score = 0.8765f};
  masked.mask = {1, 0, 1, 1, 1, 0};
  o.detections = {masked, {.category = "tv", .x0 = 0, .y0 = 0, .x1 = 8, .y1 = 6, .score = 0.3f}};
  o.last_action_collided = step % 2 == 1;
  return o;
}

void WriteLines(const fs::path& dir, const std::vector<std::string>& lines) {
  std::ofstream out(dir / "frames.jsonl");
  for (const std::string& l : lines) out << l << '\n';
}

std::vector<std::string> ReadLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// Writes two frames; returns the folder.
fs::path TwoFrames(const std::string& name) {
  fs::path dir = testing::ScratchDir(name) / "rec";
  Result<RecordingWriter> w = RecordingWriter::Create(dir, {.goal = "bed", .source = "test"});
  EXPECT_TRUE(w) << ToString(w.error());
  EXPECT_TRUE(w->Write(MakeFrame(0, true), Action::kTurnLeft));
  EXPECT_TRUE(w->Write(MakeFrame(1, false), std::nullopt));
  return dir;
}

// The error of reading the recording to its end.
Error ReadError(const fs::path& dir) {
  Result<RecordingReader> r = RecordingReader::Open(dir);
  if (!r) return r.error();
  for (;;) {
    Result<std::optional<RecordedFrame>> f = r->Next();
    if (!f) return f.error();
    if (!*f) return MakeError(ErrorCode::kInternal, "no error");
  }
}

TEST(DepthMm, RoundsToMillimetresAndMarksInvalidPixelsZero) {
  const DepthImage d{
      .width = 6, .height = 1, .depth_m = {0.5f, 1.2344f, 1.2346f, std::nanf(""), -1.0f, 70.0f}};
  const Raster<std::uint16_t> mm = EncodeDepthMm(d);
  EXPECT_EQ(mm.data, (std::vector<std::uint16_t>{500, 1234, 1235, 0, 0, 0}));
  const DepthImage back = DecodeDepthMm(mm);
  EXPECT_FLOAT_EQ(back.depth_m[1], 1.234f);
  EXPECT_TRUE(std::isnan(back.depth_m[3]));
  const DepthImage q = QuantizeDepthMm(d);
  EXPECT_EQ(EncodeDepthMm(QuantizeDepthMm(q)).data, EncodeDepthMm(q).data);  // Idempotent.
  const DepthImage again = QuantizeDepthMm(q);
  for (std::size_t i = 0; i < q.depth_m.size(); ++i) {
    if (!std::isnan(q.depth_m[i])) {
      EXPECT_EQ(again.depth_m[i], q.depth_m[i]) << i;
    }
  }
}

TEST(Recording, RoundTripsEveryFieldWithDepthAsRecorded) {
  const fs::path dir = TwoFrames("roundtrip");
  Result<RecordingReader> r = RecordingReader::Open(dir);
  ASSERT_TRUE(r) << ToString(r.error());
  EXPECT_EQ(r->header().goal, "bed");
  EXPECT_FALSE(r->header().static_map);
  for (int step = 0; step < 2; ++step) {
    Result<std::optional<RecordedFrame>> f = r->Next();
    ASSERT_TRUE(f && *f) << (f ? "end" : ToString(f.error()));
    const Observation want = MakeFrame(step, step == 0);
    const Observation& got = (*f)->observation;
    EXPECT_EQ((*f)->line, step + 1);
    EXPECT_EQ(got.step, want.step);
    EXPECT_EQ(got.pose, want.pose);  // Exact: JSON numbers round-trip.
    EXPECT_EQ(got.intrinsics, want.intrinsics);
    EXPECT_EQ(got.rgb, want.rgb);
    EXPECT_EQ(got.detections, want.detections);
    EXPECT_EQ(got.last_action_collided, want.last_action_collided);
    EXPECT_EQ(EncodeDepthMm(got.depth).data, EncodeDepthMm(want.depth).data);
    EXPECT_EQ((*f)->action, step == 0 ? std::optional<Action>(Action::kTurnLeft) : std::nullopt);
  }
  Result<std::optional<RecordedFrame>> end = r->Next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

TEST(Recording, KeepsTheStaticMapAndRefusesAUsedFolder) {
  const fs::path dir = testing::ScratchDir("static_map") / "rec";
  OccupancyGrid grid{.frame = {.rows = 3, .cols = 4, .resolution_m = 0.05, .origin = {-1.25, 0.1}}};
  grid.cells = {CellState::kFree, CellState::kOccupied, CellState::kUnknown,
                CellState::kFree, CellState::kOccupied, CellState::kFree,
                CellState::kFree, CellState::kFree,     CellState::kFree,
                CellState::kFree, CellState::kUnknown,  CellState::kOccupied};
  ASSERT_TRUE(RecordingWriter::Create(dir, {.static_map = grid}));
  Result<RecordingReader> r = RecordingReader::Open(dir);
  ASSERT_TRUE(r) << ToString(r.error());
  ASSERT_TRUE(r->header().static_map);
  EXPECT_EQ(*r->header().static_map, grid);
  const Result<RecordingWriter> again = RecordingWriter::Create(dir, {});
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, ErrorCode::kFailedPrecondition);
}

TEST(Recording, AMissingFrameFileNamesTheFileAndLine) {
  const fs::path dir = TwoFrames("missing");
  fs::remove(dir / "depth" / "000001.png");
  const Error e = ReadError(dir);
  EXPECT_EQ(e.code, ErrorCode::kNotFound) << e.message;
  EXPECT_NE(e.message.find("frames.jsonl:2"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("000001.png"), std::string::npos) << e.message;
}

TEST(Recording, ABadJsonLineNamesTheLine) {
  const fs::path dir = TwoFrames("bad_json");
  std::vector<std::string> lines = ReadLines(dir / "frames.jsonl");
  lines[1] = lines[1].substr(0, lines[1].size() / 2);
  WriteLines(dir, lines);
  const Error e = ReadError(dir);
  EXPECT_EQ(e.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(e.message.find("frames.jsonl:2: not valid JSON"), std::string::npos) << e.message;
}

TEST(Recording, AnImageOfTheWrongSizeNamesTheFileAndBothSizes) {
  const fs::path dir = TwoFrames("wrong_size");
  ASSERT_TRUE(preprocess::WritePng16(dir / "depth" / "000000.png", Raster<std::uint16_t>(5, 4)));
  Error e = ReadError(dir);
  EXPECT_EQ(e.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(e.message.find("frames.jsonl:1"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("000000.png is 4x5 but the intrinsics say 8x6"), std::string::npos)
      << e.message;
  // An 8-bit depth image is not 16UC1.
  ASSERT_TRUE(preprocess::WritePng(
      dir / "depth" / "000000.png",
      {.width = 8, .height = 6, .channels = 1, .pixels = std::vector<std::uint8_t>(48, 9)}));
  e = ReadError(dir);
  EXPECT_NE(e.message.find("not a 16-bit grey PNG"), std::string::npos) << e.message;
  // A mask that does not fit its box.
  const fs::path dir2 = TwoFrames("wrong_mask");
  ASSERT_TRUE(preprocess::WritePng(
      dir2 / "masks" / "000000_00.png",
      {.width = 2, .height = 2, .channels = 1, .pixels = std::vector<std::uint8_t>(4, 255)}));
  e = ReadError(dir2);
  EXPECT_NE(e.message.find("000000_00.png is 2x2x1, expected 3x2x1"), std::string::npos)
      << e.message;
}

TEST(Recording, MissingKeysAndBadHeadersAreNamed) {
  const fs::path dir = TwoFrames("missing_key");
  std::vector<std::string> lines = ReadLines(dir / "frames.jsonl");
  const std::size_t at = lines[0].find("\"pose\"");
  ASSERT_NE(at, std::string::npos);
  lines[0].replace(at, 6, "\"Pose\"");
  WriteLines(dir, lines);
  Error e = ReadError(dir);
  EXPECT_NE(e.message.find("frames.jsonl:1: missing key \"pose\""), std::string::npos) << e.message;
  lines = ReadLines(dir / "frames.jsonl");
  std::ofstream(dir / "recording.json") << "{\"format\": \"rosbag\", \"version\": 1}";
  e = ReadError(dir);
  EXPECT_NE(e.message.find("recording.json: format \"rosbag\""), std::string::npos) << e.message;
  fs::remove(dir / "recording.json");
  e = ReadError(dir);
  EXPECT_EQ(e.code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace reasonnavi::deploy
