// `reasonnavi decisions site.db [--json] [--map NAME]`: the cached decision per goal (goal,
// room, node, x, y, models, agreed, calls, tokens, status). Human overrides and approvals from
// review take precedence over the models' decisions. Opens the bundle read-only.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"

namespace reasonnavi::cli {
namespace {

struct DecisionsOptions {
  std::string bundle;
  std::string map;
  bool json = false;
};

int Run(const DecisionsOptions& o) {
  auto rows = reasoning::ListDecisionRows(o.bundle, o.map);
  if (!rows) return ReportError(rows.error());
  if (o.json) {
    std::string out = "[";
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const auto& r = (*rows)[i];
      char pos[96];
      if (r.has_position) std::snprintf(pos, sizeof pos, "%.3f,\"y\":%.3f", r.x, r.y);
      out +=
          std::string(i == 0 ? "" : ",") + "\n  {\"goal\":" + JsonQuote(r.goal) +
          ",\"kind\":" + JsonQuote(r.kind) +
          ",\"room\":" + (r.room_number > 0 ? std::to_string(r.room_number) : "null") +
          ",\"room_name\":" + JsonQuote(r.room_name) +
          ",\"node\":" + (r.node_number > 0 ? std::to_string(r.node_number) : "null") +
          ",\"node_id\":" + (r.node_id >= 0 ? std::to_string(r.node_id) : "null") +
          ",\"x\":" + (r.has_position ? std::string(pos) : "null,\"y\":null") +
          ",\"models\":" + JsonQuote(r.models) + ",\"strategy\":" + JsonQuote(r.strategy) +
          ",\"agreed\":" + (r.agreed ? "true" : "false") + ",\"calls\":" + std::to_string(r.calls) +
          ",\"tokens_in\":" + std::to_string(r.tokens_in) +
          ",\"tokens_out\":" + std::to_string(r.tokens_out) + ",\"status\":" + JsonQuote(r.status) +
          ",\"source\":" + JsonQuote(r.source) + ",\"error\":" + JsonQuote(r.error) + "}";
    }
    out += rows->empty() ? "]\n" : "\n]\n";
    std::fputs(out.c_str(), stdout);
    return kExitOk;
  }
  if (rows->empty()) {
    std::printf(
        "no goals reasoned yet (run: reasonnavi reason %s --goal bed --model builtin:prior)\n",
        o.bundle.c_str());
    return kExitOk;
  }
  std::printf("%-24s %-18s %5s %8s %8s  %-30s %6s %5s %13s  %s\n", "goal", "room", "node", "x", "y",
              "models", "agreed", "calls", "tokens in/out", "status");
  for (const auto& r : *rows) {
    std::string room = r.room_number > 0 ? std::to_string(r.room_number) : "-";
    if (!r.room_name.empty()) room += " " + r.room_name;
    const std::string node = r.node_number > 0 ? std::to_string(r.node_number) : "-";
    char x[32] = "-", y[32] = "-";
    if (r.has_position) {
      std::snprintf(x, sizeof x, "%.2f", r.x);
      std::snprintf(y, sizeof y, "%.2f", r.y);
    }
    const std::string tokens = std::to_string(r.tokens_in) + "/" + std::to_string(r.tokens_out);
    std::string status = r.status;
    if (!r.error.empty()) status += ": " + r.error.substr(0, 80);
    std::printf("%-24s %-18s %5s %8s %8s  %-30s %6s %5d %13s  %s\n", r.goal.substr(0, 24).c_str(),
                room.substr(0, 18).c_str(), node.c_str(), x, y, r.models.substr(0, 30).c_str(),
                r.agreed ? "yes" : "no", r.calls, tokens.c_str(), status.c_str());
  }
  return kExitOk;
}

}  // namespace

Command AddDecisionsCommand(CLI::App& app) {
  auto options = std::make_shared<DecisionsOptions>();
  CLI::App* sub = app.add_subcommand("decisions", "List the cached decision for every goal");
  sub->add_option("bundle", options->bundle, "Site bundle (site.db)")->required();
  sub->add_flag("--json", options->json, "JSON array instead of a table");
  sub->add_option("--map", options->map, "Map (floor) name when the bundle holds several");
  return Command{.app = sub, .run = [options] { return Run(*options); }};
}

}  // namespace reasonnavi::cli
