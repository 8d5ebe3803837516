// The results table (the paper's Table 1 layout) merged from eval output folders, with SR and
// SPL by episode length as a table and a plot.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "reasonnavi/sim/eval_output.hpp"

namespace reasonnavi::sim {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr std::array<const char*, 3> kTasks = {"objnav", "imgnav", "textnav"};
constexpr double kBinM = 2.0;  // Episode length bin width [m].
constexpr int kBins = 7;       // [0, 2), ..., [10, 12), [12, inf).

struct Outcome {
  double d0_m = 0.0;
  bool success = false;
  double spl = 0.0;
};

// One row: agent, reasoner and input; per task its summary entry and folder; its episodes.
struct Row {
  std::string agent, reasoner, input;
  std::map<std::string, json> tasks;
  std::map<std::string, std::string> folders;
  std::vector<Outcome> episodes;
  std::map<std::string, std::string> detectors;  // Detector settings -> the tasks using them.
};

std::string Pct(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * v;
  return s.str();
}

Result<json> ReadJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kInvalidArgument, path.string(), ": cannot read");
  try {
    json j;
    in >> j;
    if (!j.is_object() || !j.contains("tasks") || !j["tasks"].is_object()) {
      return MakeError(ErrorCode::kInvalidArgument, path.string(), ": no \"tasks\" object");
    }
    return j;
  } catch (const json::exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, path.string(), ": not JSON: ", e.what());
  }
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// The episodes of `task` in `csv` (columns task, d0_m, success, spl found by the header).
Result<std::vector<Outcome>> ReadEpisodes(const fs::path& csv, const std::string& task) {
  std::ifstream in(csv);
  std::string line;
  if (!in || !std::getline(in, line)) {
    return MakeError(ErrorCode::kInvalidArgument, csv.string(), ": cannot read");
  }
  const std::vector<std::string> header = SplitCsv(line);
  auto column = [&](const char* name) -> long {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : it - header.begin();
  };
  const long t = column("task"), d = column("d0_m"), s = column("success"), p = column("spl");
  if (t < 0 || d < 0 || s < 0 || p < 0) {
    return MakeError(ErrorCode::kInvalidArgument, csv.string(),
                     ": header lacks task, d0_m, success or spl");
  }
  std::vector<Outcome> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    if (static_cast<long>(f.size()) <= std::max({t, d, s, p}) ||
        f[static_cast<std::size_t>(t)] != task) {
      continue;
    }
    out.push_back({.d0_m = std::strtod(f[static_cast<std::size_t>(d)].c_str(), nullptr),
                   .success = f[static_cast<std::size_t>(s)] == "1",
                   .spl = std::strtod(f[static_cast<std::size_t>(p)].c_str(), nullptr)});
  }
  return out;
}

// The detector settings of a task entry in words ("" if not recorded).
std::string DetectorNote(const json& entry) {
  if (!entry.contains("detector")) return {};
  const json& d = entry["detector"];
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << "miss rate " << d.value("miss_rate", 0.0)
    << ", false positives " << d.value("false_positive_rate", 0.0) << " per frame, confusion rate "
    << d.value("confusion_rate", 0.0);
  return s.str();
}

// Adds the tasks of one folder to `rows` (a row per agent, reasoner and input).
Status AddRun(const fs::path& dir, std::vector<Row>& rows) {
  RN_ASSIGN_OR_RETURN(json summary, ReadJson(dir / "summary.json"));
  for (const char* task : kTasks) {
    if (!summary["tasks"].contains(task)) continue;
    const json& e = summary["tasks"][task];
    if (!e.contains("agent") || !e.contains("SR") || !e.contains("SPL") ||
        !e.contains("episodes")) {
      return MakeError(ErrorCode::kInvalidArgument, (dir / "summary.json").string(), ": task ",
                       task, " lacks agent, SR, SPL or episodes");
    }
    const std::string agent = e["agent"].get<std::string>();
    const std::string reasoner = e.value("reasoner", std::string());
    const std::string input = e.value("reasoner_input", std::string("not recorded"));
    auto row = std::find_if(rows.begin(), rows.end(), [&](const Row& r) {
      return r.agent == agent && r.reasoner == reasoner && r.input == input;
    });
    if (row == rows.end()) row = rows.insert(rows.end(), Row{agent, reasoner, input});
    if (row->tasks.count(task) != 0) {
      return MakeError(ErrorCode::kInvalidArgument, "results table: ", row->folders[task], " and ",
                       dir.string(), " both give ", task, " for ", agent,
                       reasoner.empty() ? "" : " / " + reasoner);
    }
    row->tasks[task] = e;
    row->folders[task] = dir.string();
    RN_ASSIGN_OR_RETURN(std::vector<Outcome> episodes, ReadEpisodes(dir / "episodes.csv", task));
    row->episodes.insert(row->episodes.end(), episodes.begin(), episodes.end());
    if (std::string note = DetectorNote(e); !note.empty()) {
      std::string& tasks = row->detectors[note];
      tasks += (tasks.empty() ? "" : ", ") + std::string(task);
    }
  }
  return OkStatus();
}

int BinOf(double d0_m) {
  return std::clamp(static_cast<int>(std::floor(d0_m / kBinM)), 0, kBins - 1);
}

std::string BinName(int b) {
  if (b == kBins - 1) return std::to_string(static_cast<int>(b * kBinM)) + "+ m";
  return std::to_string(static_cast<int>(b * kBinM)) + "-" +
         std::to_string(static_cast<int>((b + 1) * kBinM)) + " m";
}

struct BinStats {
  int n = 0;
  double sr = 0.0, spl = 0.0;  // Means.
};

std::array<BinStats, kBins> ByLength(const std::vector<Outcome>& episodes) {
  std::array<BinStats, kBins> bins{};
  for (const Outcome& o : episodes) {
    BinStats& b = bins[static_cast<std::size_t>(BinOf(o.d0_m))];
    ++b.n;
    b.sr += o.success ? 1.0 : 0.0;
    b.spl += o.spl;
  }
  for (BinStats& b : bins) {
    if (b.n > 0) {
      b.sr /= b.n;
      b.spl /= b.n;
    }
  }
  return bins;
}

std::string RowName(const Row& r) {
  return r.reasoner.empty() ? r.agent : r.agent + " / " + r.reasoner;
}

std::string TableMarkdown(const std::vector<Row>& rows) {
  std::ostringstream out;
  out << "| Agent / reasoner | Reasoner saw | ObjectNav SR | ObjectNav SPL | ImageNav SR | "
         "ImageNav SPL | TextNav SR | TextNav SPL | Episodes |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    out << "| " << RowName(r) << " | " << r.input;
    std::string episodes;
    for (const char* t : kTasks) {
      const auto it = r.tasks.find(t);
      if (it == r.tasks.end()) {
        out << " | - | -";
        continue;
      }
      out << " | " << Pct(it->second["SR"].get<double>()) << " | "
          << Pct(it->second["SPL"].get<double>());
      episodes += (episodes.empty() ? "" : ", ") + std::string(t) + " " +
                  std::to_string(it->second["episodes"].get<int>());
    }
    out << " | " << episodes << " |\n";
  }
  return out.str();
}

std::string LengthMarkdown(const std::vector<Row>& rows) {
  std::string text = "| Agent / reasoner | Reasoner saw |";
  std::string rule = "|---|---|";
  for (int b = 0; b < kBins; ++b) {
    text += " " + BinName(b) + " |";
    rule += "---|";
  }
  text += "\n" + rule + "\n";
  for (const Row& r : rows) {
    text += "| " + RowName(r) + " | " + r.input + " |";
    for (const BinStats& b : ByLength(r.episodes)) {
      text += b.n == 0 ? std::string(" - |")
                       : " " + Pct(b.sr) + " / " + Pct(b.spl) + " (" + std::to_string(b.n) + ") |";
    }
    text += "\n";
  }
  return text;
}

// The colour of row k (BGR).
cv::Scalar RowColour(std::size_t k) {
  static const std::array<cv::Scalar, 8> kColours = {
      cv::Scalar(180, 110, 30),  cv::Scalar(30, 120, 230), cv::Scalar(40, 160, 40),
      cv::Scalar(40, 40, 200),   cv::Scalar(170, 90, 150), cv::Scalar(60, 90, 140),
      cv::Scalar(190, 120, 220), cv::Scalar(120, 120, 120)};
  return kColours[k % kColours.size()];
}

// SR (solid, filled dots) and SPL (thin, open squares) against the length bin, per row; bins
// without episodes are left out of a row's lines.
void PlotRows(cv::Mat& img, const std::vector<Row>& rows, cv::Rect area) {
  for (std::size_t k = 0; k < rows.size(); ++k) {
    // Rows side by side within a bin, so that equal values stay visible.
    const int dx =
        static_cast<int>(7 * (2 * static_cast<int>(k) + 1 - static_cast<int>(rows.size())) / 2);
    auto at = [&](int bin, double v) {
      return cv::Point(area.x + (2 * bin + 1) * area.width / (2 * kBins) + dx,
                       area.y + static_cast<int>(std::lround((1.0 - v) * area.height)));
    };
    const auto bins = ByLength(rows[k].episodes);
    const cv::Scalar c = RowColour(k);
    std::optional<cv::Point> last_sr, last_spl;
    for (int b = 0; b < kBins; ++b) {
      const BinStats& s = bins[static_cast<std::size_t>(b)];
      if (s.n == 0) continue;
      const cv::Point sr = at(b, s.sr), spl = at(b, s.spl);
      if (last_sr) cv::line(img, *last_sr, sr, c, 2, cv::LINE_AA);
      if (last_spl) cv::line(img, *last_spl, spl, c, 1, cv::LINE_AA);
      cv::circle(img, sr, 5, c, -1, cv::LINE_AA);
      cv::rectangle(img, spl - cv::Point(4, 4), spl + cv::Point(4, 4), c, 1, cv::LINE_AA);
      last_sr = sr;
      last_spl = spl;
    }
  }
}

void Text(cv::Mat& img, const std::string& text, cv::Point org, double scale = 0.5,
          const cv::Scalar& colour = cv::Scalar(0, 0, 0)) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

// Axes, grid, bin names, title and legend around `area`.
void PlotFrame(cv::Mat& img, const std::vector<Row>& rows, cv::Rect area) {
  for (int pct = 0; pct <= 100; pct += 20) {
    const int y = area.y + (100 - pct) * area.height / 100;
    cv::line(img, {area.x, y}, {area.x + area.width, y}, cv::Scalar(225, 225, 225), 1);
    Text(img, std::to_string(pct), {area.x - 34, y + 5});
  }
  cv::rectangle(img, area, cv::Scalar(0, 0, 0), 1);
  for (int b = 0; b < kBins; ++b) {
    Text(img, BinName(b),
         {area.x + (2 * b + 1) * area.width / (2 * kBins) - 26, area.y + area.height + 20});
  }
  Text(img, "episode length: start geodesic to the goal",
       {area.x + area.width / 2 - 170, area.y + area.height + 44});
  Text(img, "SR and SPL [%] against episode length", {area.x, area.y - 14}, 0.6);
  int y = area.y + area.height + 76;
  Text(img, "filled dot, thick line: SR    open square, thin line: SPL", {area.x, y});
  for (std::size_t k = 0; k < rows.size(); ++k) {
    y += 22;
    cv::line(img, {area.x, y - 5}, {area.x + 30, y - 5}, RowColour(k), 2, cv::LINE_AA);
    cv::circle(img, {area.x + 15, y - 5}, 5, RowColour(k), -1, cv::LINE_AA);
    Text(img, RowName(rows[k]) + " - " + rows[k].input, {area.x + 40, y});
  }
}

Status DrawLengthPlot(const std::vector<Row>& rows, const fs::path& png) {
  const cv::Rect area(70, 50, 760, 320);
  const int height = area.y + area.height + 100 + 22 * static_cast<int>(rows.size());
  cv::Mat img(height, area.x + area.width + 40, CV_8UC3, cv::Scalar(255, 255, 255));
  PlotFrame(img, rows, area);
  PlotRows(img, rows, area);
  try {
    if (!cv::imwrite(png.string(), img)) {
      return MakeError(ErrorCode::kPermissionDenied, png.string(), ": cannot write");
    }
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, png.string(), ": ", e.what());
  }
  return OkStatus();
}

}  // namespace

Status WriteResultsTable(const std::vector<fs::path>& run_dirs, const fs::path& out_md) {
  if (run_dirs.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "results table: no eval output folders given");
  }
  std::vector<Row> rows;
  for (const fs::path& dir : run_dirs) RN_RETURN_IF_ERROR(AddRun(dir, rows));
  fs::path png = out_md;
  png.replace_filename(out_md.stem().string() + "_vs_length.png");
  std::ostringstream md;
  md << TableMarkdown(rows) << "\n"
     << "SR and SPL in %. Built-in 2D simulator (reasonnavi sim), not HM3D. \"Reasoner saw\" "
        "is what the reasoner behind the agent was given: ground truth (scene.json's objects "
        "and rooms: upper bounds), plan labels (the site preprocessed from the scene's plan, "
        "rooms named by its text), no labels (the same without any text on the plan) or "
        "cached decisions (a bundle's, made by `reasonnavi reason`).\n\n"
     << "SR / SPL in % by episode length (geodesic distance from the start to the goal), "
        "episodes in brackets; plot: "
     << png.filename().string() << "\n\n"
     << LengthMarkdown(rows);
  md << "\n";
  for (const Row& r : rows) {
    for (const auto& [note, tasks] : r.detectors) {
      md << "\nDetector (" << RowName(r) << ", " << r.input << "; " << tasks << "): " << note
         << ".\n";
    }
  }
  {
    std::ofstream out(out_md, std::ios::trunc);
    if (!out) return MakeError(ErrorCode::kPermissionDenied, out_md.string(), ": cannot write");
    out << md.str();
    if (!out) return MakeError(ErrorCode::kInternal, out_md.string(), ": write failed");
  }
  return DrawLengthPlot(rows, png);
}

}  // namespace reasonnavi::sim
