// The OpenCV DNN detector on the tiny generated models of tests/data/yolo (make_models.py says
// what each outputs): real loading, letterbox, decoding and NMS with known expected boxes.
#include "reasonnavi/executor/onnx_detector.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace reasonnavi::executor {
namespace {

const std::string kDir = std::string(REASONNAVI_TEST_DATA_DIR) + "/yolo/";

OnnxDetectorConfig Config(const std::string& model) {
  return {.model_path = kDir + model,
          .classes_path = kDir + "classes.txt",
          .input_width = 64,
          .input_height = 64};
}

// A black 128x96 frame: letterbox scale 0.5, 8 px of padding above and below (input = frame / 2
// + (0, 8)). `paint` fills a frame rectangle with an RGB colour.
Observation Frame() {
  Observation obs;
  obs.rgb.width = 128;
  obs.rgb.height = 96;
  obs.rgb.channels = 3;
  obs.rgb.pixels.assign(obs.rgb.size_bytes(), 0);
  return obs;
}
void Paint(Observation& obs, int x0, int y0, int x1, int y1, std::uint8_t r, std::uint8_t g,
           std::uint8_t b) {
  for (int v = y0; v < y1; ++v) {
    for (int u = x0; u < x1; ++u) {
      const std::size_t p = 3 * (static_cast<std::size_t>(v) * 128 + static_cast<std::size_t>(u));
      obs.rgb.pixels[p] = r;
      obs.rgb.pixels[p + 1] = g;
      obs.rgb.pixels[p + 2] = b;
    }
  }
}

Detection Box(const std::string& category, int x0, int y0, int x1, int y1) {
  return {.category = category, .x0 = x0, .y0 = y0, .x1 = x1, .y1 = y1};
}
void ExpectBox(const Detection& got, const Detection& want, float score) {
  EXPECT_EQ(got.category, want.category);
  EXPECT_EQ(std::vector<int>({got.x0, got.y0, got.x1, got.y1}),
            std::vector<int>({want.x0, want.y0, want.x1, want.y1}))
      << want.category;
  EXPECT_NEAR(got.score, score, 1e-5) << want.category;
  EXPECT_TRUE(got.mask.empty());
}

std::vector<Detection> DetectWith(const OnnxDetectorConfig& config, const Observation& obs) {
  auto det = OnnxDetector::Load(config);
  EXPECT_TRUE(det.has_value()) << ToString(det.error());
  if (!det) return {};
  auto found = (*det)->Detect(obs);
  EXPECT_TRUE(found.has_value()) << ToString(found.error());
  return found ? *found : std::vector<Detection>{};
}

TEST(OnnxDetector, DecodesYoloV8WithLetterboxAndPerClassNms) {
  auto det = OnnxDetector::Load(Config("yolo_v8.onnx"));
  ASSERT_TRUE(det.has_value()) << ToString(det.error());
  EXPECT_EQ((*det)->layout(), YoloLayout::kV8);
  EXPECT_EQ((*det)->classes(), (std::vector<std::string>{"chair", "bed", "tv"}));
  auto found = (*det)->Detect(Frame());
  ASSERT_TRUE(found.has_value()) << ToString(found.error());
  // Anchor 0 chair 0.9 (input 8..24 x 8..24); anchor 1 (chair 0.8, IoU 0.78) suppressed;
  // anchor 2 bed 0.7 kept (other class); anchor 3 bed 0.2 below the threshold.
  ASSERT_EQ(found->size(), 2U);
  ExpectBox((*found)[0], Box("chair", 16, 0, 48, 32), 0.9f);
  ExpectBox((*found)[1], Box("bed", 20, 0, 52, 32), 0.7f);
}

TEST(OnnxDetector, DecodesYoloV5WithObjectness) {
  const std::vector<Detection> found = DetectWith(Config("yolo_v5.onnx"), Frame());
  // Anchor 3: bed 1.0 but objectness 0.2, so 0.2 < 0.25.
  ASSERT_EQ(found.size(), 2U);
  ExpectBox(found[0], Box("chair", 16, 0, 48, 32), 0.9f);
  ExpectBox(found[1], Box("bed", 20, 0, 52, 32), 0.7f);
}

TEST(OnnxDetector, ScoresComeFromTheRgbInput) {
  // The tv score of anchor 6 (input patch x 32..48, y 16..32) is 0.5 x its mean red: paint
  // the frame rectangle that letterboxes onto it.
  Observation red = Frame();
  Paint(red, 64, 16, 96, 48, 255, 0, 0);
  for (const char* model : {"yolo_v8.onnx", "yolo_v5.onnx"}) {
    const std::vector<Detection> found = DetectWith(Config(model), red);
    ASSERT_EQ(found.size(), 3U) << model;
    ExpectBox(found[2], Box("tv", 64, 16, 96, 48), 0.5f);
  }
  Observation blue = Frame();  // Blue in the red channel's place would mean a BGR/RGB swap.
  Paint(blue, 64, 16, 96, 48, 0, 0, 255);
  EXPECT_EQ(DetectWith(Config("yolo_v8.onnx"), blue).size(), 2U);
}

TEST(OnnxDetector, ThresholdsComeFromTheConfig) {
  OnnxDetectorConfig low = Config("yolo_v8.onnx");
  low.score_threshold = 0.15;  // Above the padding's tv score (0.11).
  std::vector<Detection> found = DetectWith(low, Frame());
  ASSERT_EQ(found.size(), 3U);  // + anchor 3 bed 0.2 at input 44..52 x 44..52.
  ExpectBox(found[2], Box("bed", 88, 72, 104, 88), 0.2f);

  OnnxDetectorConfig loose = Config("yolo_v8.onnx");
  loose.nms_iou = 0.9;  // Anchors 0 and 1 overlap by IoU 0.78: both chairs stay.
  found = DetectWith(loose, Frame());
  ASSERT_EQ(found.size(), 3U);
  ExpectBox(found[1], Box("chair", 20, 0, 52, 32), 0.8f);

  OnnxDetectorConfig one = Config("yolo_v8.onnx");
  one.max_detections = 1;
  EXPECT_EQ(DetectWith(one, Frame()).size(), 1U);
}

TEST(OnnxDetector, WrongOutputShapeNamesTheFileTheShapeAndTheClassCount) {
  auto det = OnnxDetector::Load(Config("bad_shape.onnx"));
  ASSERT_FALSE(det.has_value());
  EXPECT_EQ(det.error().code, ErrorCode::kInvalidArgument);
  const std::string& m = det.error().message;
  EXPECT_NE(m.find(kDir + "bad_shape.onnx"), std::string::npos) << m;
  EXPECT_NE(m.find("[1, 6, 16]"), std::string::npos) << m;
  EXPECT_NE(m.find("C = 3"), std::string::npos) << m;
  EXPECT_NE(m.find("classes.txt"), std::string::npos) << m;
}

TEST(OnnxDetector, ClassCountMismatchIsReported) {
  const std::filesystem::path names =
      std::filesystem::temp_directory_path() / "reasonnavi_onnx_five_classes.txt";
  std::ofstream(names) << "chair\nbed\ntv\nsofa\n\n  toilet  \n";
  OnnxDetectorConfig config = Config("yolo_v8.onnx");
  config.classes_path = names.string();
  auto classes = LoadClassNames(config.classes_path);
  ASSERT_TRUE(classes.has_value());
  EXPECT_EQ(classes->back(), "toilet");  // Trimmed; the blank line skipped.
  auto det = OnnxDetector::Load(config);
  ASSERT_FALSE(det.has_value());
  EXPECT_NE(det.error().message.find("[1, 7, 16]"), std::string::npos) << det.error().message;
  EXPECT_NE(det.error().message.find("C = 5"), std::string::npos) << det.error().message;
  EXPECT_NE(det.error().message.find(names.string()), std::string::npos);
  std::filesystem::remove(names);
}

TEST(OnnxDetector, ForcedLayoutMustFit) {
  OnnxDetectorConfig config = Config("yolo_v8.onnx");
  config.layout = YoloLayout::kV5;
  auto det = OnnxDetector::Load(config);
  ASSERT_FALSE(det.has_value());
  EXPECT_NE(det.error().message.find("is not the YOLOv5 layout"), std::string::npos);
}

TEST(OnnxDetector, MissingFilesAreNotFound) {
  OnnxDetectorConfig config = Config("yolo_v8.onnx");
  config.classes_path = kDir + "no_such_classes.txt";
  auto det = OnnxDetector::Load(config);
  ASSERT_FALSE(det.has_value());
  EXPECT_EQ(det.error().code, ErrorCode::kNotFound);
  EXPECT_NE(det.error().message.find("no_such_classes.txt"), std::string::npos);

  det = OnnxDetector::Load(Config("no_such_model.onnx"));
  ASSERT_FALSE(det.has_value());
  EXPECT_EQ(det.error().code, ErrorCode::kNotFound);
  EXPECT_NE(det.error().message.find("no_such_model.onnx"), std::string::npos);
}

TEST(OnnxDetector, NotAModelDoesNotLoad) {
  OnnxDetectorConfig config = Config("classes.txt");  // A text file as the model.
  auto det = OnnxDetector::Load(config);
  ASSERT_FALSE(det.has_value());
  EXPECT_EQ(det.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(det.error().message.find("classes.txt does not load"), std::string::npos)
      << det.error().message;
}

TEST(OnnxDetector, FrameWithoutColourIsRejected) {
  auto det = OnnxDetector::Load(Config("yolo_v8.onnx"));
  ASSERT_TRUE(det.has_value());
  Observation obs;
  obs.step = 4;
  auto found = (*det)->Detect(obs);
  ASSERT_FALSE(found.has_value());
  EXPECT_EQ(found.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(found.error().message.find("frame 4 has no RGB image"), std::string::npos);
}

TEST(OnnxDetector, ConfigIsValidated) {
  const auto bad = [](auto edit) {
    OnnxDetectorConfig c = Config("yolo_v8.onnx");
    edit(c);
    return Validate(c);
  };
  EXPECT_TRUE(Validate(Config("yolo_v8.onnx")).has_value());
  EXPECT_NE(bad([](auto& c) { c.score_threshold = 1.5; }).error().message.find("score_threshold"),
            std::string::npos);
  EXPECT_NE(bad([](auto& c) { c.nms_iou = -0.1; }).error().message.find("nms_iou"),
            std::string::npos);
  EXPECT_NE(bad([](auto& c) { c.input_width = 0; }).error().message.find("input_width"),
            std::string::npos);
  EXPECT_NE(bad([](auto& c) { c.max_detections = 0; }).error().message.find("max_detections"),
            std::string::npos);
  EXPECT_NE(bad([](auto& c) { c.pad_value = 256; }).error().message.find("pad_value"),
            std::string::npos);
  EXPECT_NE(bad([](auto& c) { c.model_path.clear(); }).error().message.find("model_path"),
            std::string::npos);
  EXPECT_FALSE(ParseYoloLayout("v7").has_value());
  EXPECT_EQ(*ParseYoloLayout("v8"), YoloLayout::kV8);
}

}  // namespace
}  // namespace reasonnavi::executor
