// Evaluation outputs: summary.json, episodes.csv, results.md, trajectory PNGs; PNG encoding.
#include "reasonnavi/sim/eval_output.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene_generation.hpp"

namespace reasonnavi::sim {

Result<EncodedImage> EncodePngImage(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != image.size_bytes()) {
    return MakeError(ErrorCode::kInvalidArgument, "EncodePngImage: inconsistent image ",
                     image.width, "x", image.height, "x", image.channels);
  }
  try {
    cv::Mat m(image.height, image.width, CV_8UC(image.channels),
              const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat bgr;
    if (image.channels == 3) {
      cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
    } else if (image.channels == 4) {
      cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGRA);
    } else {
      bgr = m;
    }
    std::vector<std::uint8_t> buf;
    if (!cv::imencode(".png", bgr, buf))
      return MakeError(ErrorCode::kInternal, "PNG encoding failed");
    return buf;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "PNG encoding failed: ", e.what());
  }
}

Status WritePngFile(const std::filesystem::path& path, const Image& image) {
  RN_ASSIGN_OR_RETURN(EncodedImage png, EncodePngImage(image));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) return MakeError(ErrorCode::kInternal, path.string(), ": write failed");
  return OkStatus();
}

namespace {

using nlohmann::json;

std::string Fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "inf";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

json SummaryJson(const MetricSummary& s, const std::string& agent) {
  return json{{"agent", agent},
              {"episodes", s.episodes},
              {"SR", s.success_rate},
              {"SPL", s.spl},
              {"SoftSPL", s.soft_spl},
              {"DTG", s.dtg_m},
              {"mean_steps", s.mean_steps},
              {"collisions", s.mean_collisions}};
}

// Text centred on `at` on a white box, legible over any map.
void LabelBox(cv::Mat& img, const std::string& text, cv::Point2d at, const cv::Scalar& colour) {
  constexpr double kScale = 0.5;
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, kScale, 1, &baseline);
  const cv::Point org(static_cast<int>(at.x) - sz.width / 2,
                      static_cast<int>(at.y) - 10);  // Above the object's centre.
  cv::rectangle(img, org + cv::Point(-3, baseline), org + cv::Point(sz.width + 3, -sz.height - 3),
                cv::Scalar(255, 255, 255), -1);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, kScale, colour, 1, cv::LINE_AA);
}

// `map` with a legend strip below it: one sample mark per item, as DrawTrajectory draws it.
cv::Mat WithLegend(const cv::Mat& map, bool success) {
  constexpr int kRowH = 24;
  const int width = std::max(map.cols, 720);
  cv::Mat out(map.rows + 2 * kRowH + 8, width, CV_8UC3, cv::Scalar(255, 255, 255));
  map.copyTo(out(cv::Rect(0, 0, map.cols, map.rows)));
  cv::line(out, {0, map.rows}, {width, map.rows}, cv::Scalar(150, 150, 150), 1);
  int x = 8;
  int y = map.rows + kRowH - 4;
  auto text = [&](const std::string& t) {
    cv::putText(out, t, {x + 24, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.48, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    int baseline = 0;
    x += 24 + cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, 0.48, 1, &baseline).width + 18;
  };
  cv::circle(out, {x + 9, y}, 7, cv::Scalar(220, 120, 0), -1, cv::LINE_AA);
  text("start");
  cv::circle(out, {x + 9, y}, 7, success ? cv::Scalar(0, 160, 0) : cv::Scalar(0, 0, 200), -1,
             cv::LINE_AA);
  text(success ? "end (success)" : "end (failure)");
  cv::line(out, {x, y}, {x + 18, y}, cv::Scalar(30, 30, 220), 2, cv::LINE_AA);
  text("path");
  cv::circle(out, {x + 9, y}, 8, cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
  cv::putText(out, "1", {x + 5, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(200, 0, 200), 1,
              cv::LINE_AA);
  text("candidates, in rank order");
  cv::drawMarker(out, {x + 9, y}, cv::Scalar(200, 0, 200), cv::MARKER_STAR, 16, 2, cv::LINE_AA);
  text("headed for last");
  x = 8;
  y += kRowH;
  cv::rectangle(out, {x + 2, y - 7}, {x + 16, y + 7}, cv::Scalar(90, 200, 90), -1);
  text("target");
  cv::rectangle(out, {x + 2, y - 7}, {x + 16, y + 7}, cv::Scalar(200, 200, 200), -1);
  text("other object");
  cv::rectangle(out, {x + 2, y - 7}, {x + 16, y + 7}, cv::Scalar(40, 40, 40), -1);
  text("wall");
  return out;
}

}  // namespace

Status DrawTrajectory(const EpisodeResult& r, const Scene& scene,
                      const std::filesystem::path& path) {
  const GridFrame& f = scene.walls.frame;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](Point2 p) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  };
  for (const auto& p : r.trajectory) grow(p.position());
  for (const Point2& c : r.candidates) grow(c);
  grow(r.start.position());
  std::vector<int> targets;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (std::find(r.target_ids.begin(), r.target_ids.end(), scene.objects[i].id) !=
        r.target_ids.end()) {
      targets.push_back(static_cast<int>(i));
      for (const auto& v : scene.objects[i].polygon.vertices) grow(v);
    }
  }
  if (r.waypoint) grow(*r.waypoint);
  const double margin = 1.5;
  const Box2 b = f.WorldBounds();
  x0 = std::max(b.min.x, x0 - margin);
  y0 = std::max(b.min.y, y0 - margin);
  x1 = std::min(b.max.x, x1 + margin);
  y1 = std::min(b.max.y, y1 + margin);
  const double span = std::max(x1 - x0, y1 - y0);
  const double scale = 800.0 / std::max(span, 1.0);  // px per metre
  const int w = std::max(1, static_cast<int>(std::ceil((x1 - x0) * scale)));
  const int h = std::max(1, static_cast<int>(std::ceil((y1 - y0) * scale)));
  auto px = [&](Point2 p) { return cv::Point2d((p.x - x0) * scale, (y1 - p.y) * scale); };
  auto ipx = [&](Point2 p) {
    const cv::Point2d q = px(p);
    return cv::Point(static_cast<int>(std::lround(q.x * 16)),
                     static_cast<int>(std::lround(q.y * 16)));
  };
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  // Map cells.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Point2 wpt{x0 + (u + 0.5) / scale, y1 - (v + 0.5) / scale};
      const auto cell = f.WorldToCell(wpt);
      if (!cell) continue;
      const CellState s = scene.walls.at(*cell);
      if (s == CellState::kOccupied) {
        img.at<cv::Vec3b>(v, u) = {40, 40, 40};
      } else if (s == CellState::kUnknown) {
        img.at<cv::Vec3b>(v, u) = {170, 170, 170};
      }
    }
  }
  auto poly_pts = [&](const Polygon2& poly) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly.vertices) pts.push_back(ipx(p));
    return pts;
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const bool target =
        std::find(targets.begin(), targets.end(), static_cast<int>(i)) != targets.end();
    std::vector<std::vector<cv::Point>> pts{poly_pts(scene.objects[i].polygon)};
    cv::fillPoly(img, pts, target ? cv::Scalar(90, 200, 90) : cv::Scalar(200, 200, 200),
                 cv::LINE_AA, 4);
    cv::polylines(img, pts, true, target ? cv::Scalar(0, 120, 0) : cv::Scalar(120, 120, 120), 1,
                  cv::LINE_AA, 4);
  }
  for (int t : targets) {  // Target names on top of every object, on a white box.
    const Point2 c = Centroid({scene.objects[static_cast<std::size_t>(t)].polygon, {}});
    LabelBox(img, scene.objects[static_cast<std::size_t>(t)].id, px(c), cv::Scalar(0, 90, 0));
  }
  // Path.
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    cv::line(img, ipx(r.trajectory[i - 1].position()), ipx(r.trajectory[i].position()),
             cv::Scalar(30, 30, 220), 2, cv::LINE_AA, 4);
  }
  auto pose_marker = [&](const Pose2& p, const cv::Scalar& colour) {
    const cv::Point c = ipx(p.position());
    cv::circle(img, c, static_cast<int>(0.18 * scale * 16), colour, -1, cv::LINE_AA, 4);
    const Point2 tip{p.x + 0.4 * std::cos(p.yaw), p.y + 0.4 * std::sin(p.yaw)};
    cv::line(img, c, ipx(tip), colour, 2, cv::LINE_AA, 4);
  };
  pose_marker(r.start, cv::Scalar(220, 120, 0));
  pose_marker(r.final_pose, r.success ? cv::Scalar(0, 160, 0) : cv::Scalar(0, 0, 200));
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {  // Numbered in rank order.
    const cv::Point2d c = px(r.candidates[k]);
    const cv::Point at(static_cast<int>(c.x), static_cast<int>(c.y));
    cv::circle(img, at, 9, cv::Scalar(255, 255, 255), -1, cv::LINE_AA);
    cv::circle(img, at, 9, cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
    cv::putText(img, std::to_string(k + 1), at + cv::Point(-4, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(200, 0, 200), 1, cv::LINE_AA);
  }
  if (r.waypoint) {
    const cv::Point2d c = px(*r.waypoint);
    cv::drawMarker(img, cv::Point(static_cast<int>(c.x), static_cast<int>(c.y)),
                   cv::Scalar(200, 0, 200), cv::MARKER_STAR, 18, 2, cv::LINE_AA);
  }
  std::ostringstream title;
  title << r.episode_id << "  " << (r.success ? "SUCCESS" : "FAIL") << "  SPL " << Fmt(r.spl, 2)
        << "  steps " << r.steps << "  DTG " << Fmt(r.dtg_m, 2) << " m";
  cv::rectangle(img, cv::Point(0, 0), cv::Point(w, 22), cv::Scalar(255, 255, 255), -1);
  cv::putText(img, title.str(), cv::Point(5, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  img = WithLegend(img, r.success);
  try {
    if (!cv::imwrite(path.string(), img))
      return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, path.string(), ": ", e.what());
  }
  return OkStatus();
}

namespace {

// summary.json with this run's task entry, merged with the other tasks already there.
Status WriteSummary(const EvalResults& results, const EvalConfig& config, const EvalRunLabel& label,
                    const std::filesystem::path& dir) {
  const std::string task(TaskName(results.task));
  json summary = json::object();
  const auto summary_path = dir / "summary.json";
  if (std::ifstream in(summary_path); in) {
    try {
      in >> summary;
    } catch (const json::exception&) {
      summary = json::object();
    }
    if (!summary.is_object()) summary = json::object();
  }
  if (!summary.contains("tasks") || !summary["tasks"].is_object())
    summary["tasks"] = json::object();
  summary["format"] = "reasonnavi-eval/1";
  json& entry = summary["tasks"][task];
  entry = SummaryJson(results.summary, results.agent);
  entry["reasoner"] = label.reasoner;
  entry["reasoner_input"] = label.input.empty() ? std::string("not recorded") : label.input;
  entry["seed"] = config.random_seed;
  entry["max_steps"] = config.sim.agent.max_steps;
  entry["success"] = config.success.mode == SuccessMode::kObjectDistance
                         ? "object-distance " + Fmt(config.success.success_distance_m, 2) + " m"
                         : "habitat-viewpoints";
  entry["detector"] = json{{"miss_rate", config.sim.detector.miss_rate},
                           {"false_positive_rate", config.sim.detector.false_positive_rate},
                           {"confusion_rate", config.sim.detector.confusion_rate}};
  std::ofstream out(summary_path, std::ios::trunc);
  if (!out) return MakeError(ErrorCode::kPermissionDenied, summary_path.string(), ": cannot write");
  out << summary.dump(2) << "\n";
  return OkStatus();
}

std::string CsvField(std::string text) {
  for (char& c : text) c = c == ',' ? ';' : c == '\n' ? ' ' : c;
  return text;
}

// episodes.csv: rows of other tasks are kept, this task's rows replaced.
Status WriteEpisodesCsv(const EvalResults& results, const std::filesystem::path& dir) {
  const std::string task(TaskName(results.task));
  const auto csv_path = dir / "episodes.csv";
  const std::string header =
      "task,episode,scene,agent,goal,targets,start_x,start_y,start_yaw,final_x,final_y,stop_called,"
      "success,spl,"
      "soft_spl,d0_m,dtg_m,path_m,steps,collisions,waypoint_x,waypoint_y,error,outcome";
  std::vector<std::string> kept;
  if (std::ifstream in(csv_path); in) {
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      if (line.rfind(task + ",", 0) != 0 && !line.empty()) kept.push_back(line);
    }
  }
  std::ofstream out(csv_path, std::ios::trunc);
  if (!out) return MakeError(ErrorCode::kPermissionDenied, csv_path.string(), ": cannot write");
  out << header << "\n";
  for (const auto& l : kept) out << l << "\n";
  for (const auto& r : results.episodes) {
    std::string targets;
    for (const auto& t : r.target_ids) targets += (targets.empty() ? "" : ";") + t;
    out << task << "," << r.episode_id << "," << r.scene << "," << results.agent << ","
        << r.goal_category << "," << targets << "," << Fmt(r.start.x, 3) << "," << Fmt(r.start.y, 3)
        << "," << Fmt(r.start.yaw, 3) << "," << Fmt(r.final_pose.x, 3) << ","
        << Fmt(r.final_pose.y, 3) << "," << (r.stop_called ? 1 : 0) << "," << (r.success ? 1 : 0)
        << "," << Fmt(r.spl) << "," << Fmt(r.soft_spl) << "," << Fmt(r.d0_m, 3) << ","
        << Fmt(r.dtg_m, 3) << "," << Fmt(r.path_length_m, 3) << "," << r.steps << ","
        << r.collisions << "," << (r.waypoint ? Fmt(r.waypoint->x, 3) : "") << ","
        << (r.waypoint ? Fmt(r.waypoint->y, 3) : "") << "," << CsvField(r.agent_error) << ","
        << CsvField(r.agent_outcome) << "\n";
  }
  return OkStatus();
}

}  // namespace

Status WriteEvalOutputs(const EvalResults& results, const std::vector<Scene>& scenes,
                        const EvalConfig& config, const std::filesystem::path& dir,
                        bool trajectory_pngs) {
  return WriteEvalOutputs(results, scenes, config, dir, EvalRunLabel{}, trajectory_pngs);
}

Status WriteEvalOutputs(const EvalResults& results, const std::vector<Scene>& scenes,
                        const EvalConfig& config, const std::filesystem::path& dir,
                        const EvalRunLabel& label, bool trajectory_pngs) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return MakeError(ErrorCode::kPermissionDenied, dir.string(), ": cannot create: ", ec.message());
  RN_RETURN_IF_ERROR(WriteSummary(results, config, label, dir));
  RN_RETURN_IF_ERROR(WriteEpisodesCsv(results, dir));
  RN_RETURN_IF_ERROR(WriteResultsTable({dir}, dir / "results.md"));
  if (!trajectory_pngs) return OkStatus();
  const std::string task(TaskName(results.task));
  const auto traj_dir = dir / "trajectories";
  std::filesystem::create_directories(traj_dir, ec);
  for (std::size_t i = 0; i < results.episodes.size(); ++i) {
    const auto& r = results.episodes[i];
    std::ostringstream name;
    name << task << "_" << std::setw(4) << std::setfill('0') << i << ".png";
    RN_RETURN_IF_ERROR(
        DrawTrajectory(r, scenes[static_cast<std::size_t>(r.scene_index)], traj_dir / name.str()));
  }
  return OkStatus();
}

}  // namespace reasonnavi::sim
