// The reasonnavi agent's perception choices: seeded sim detector or ONNX detector, and masks.
#include "reasonnavi/deploy/perception.hpp"

#include <memory>
#include <utility>

#include "reasonnavi/sim/seeded_detector.hpp"

namespace reasonnavi::deploy {

PerceptionFactory MakeSeededPerception() {
  return [](const sim::EpisodeContext& ctx) -> Result<executor::Perception> {
    return executor::Perception{
        .detector = std::make_shared<sim::SeededDetector>(ctx.world, ctx.episode.seed)};
  };
}

Result<PerceptionFactory> MakeOnnxPerception(const executor::OnnxDetectorConfig& config) {
  RN_ASSIGN_OR_RETURN(std::vector<std::string> classes,
                      executor::LoadClassNames(config.classes_path));
  RN_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, executor::ReadModelFile(config.model_path));
  auto model = std::make_shared<const std::vector<std::uint8_t>>(std::move(bytes));
  auto names = std::make_shared<const std::vector<std::string>>(std::move(classes));
  // Load once now, so that a bad model fails before any episode runs.
  RN_RETURN_IF_ERROR(executor::OnnxDetector::Load(config, *model, *names));
  return PerceptionFactory(
      [config, model, names](const sim::EpisodeContext&) -> Result<executor::Perception> {
        RN_ASSIGN_OR_RETURN(std::unique_ptr<executor::OnnxDetector> detector,
                            executor::OnnxDetector::Load(config, *model, *names));
        return executor::Perception{.detector = std::move(detector)};
      });
}

PerceptionFactory WithMasks(PerceptionFactory base, executor::MaskSource masks,
                            executor::DepthSegmenterConfig segmenter) {
  return [base = std::move(base), masks,
          segmenter](const sim::EpisodeContext& ctx) -> Result<executor::Perception> {
    RN_ASSIGN_OR_RETURN(executor::Perception p, base(ctx));
    if (!p.segmenter) p.segmenter = std::make_shared<executor::DepthModeSegmenter>(segmenter);
    p.masks = masks;
    return p;
  };
}

}  // namespace reasonnavi::deploy
