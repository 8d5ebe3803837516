// reasonnavi/sim/metrics.hpp
//
// Habitat navigation metrics (habitat-lab habitat/tasks/nav/nav.py; docs/design.md §3.7):
//   success S = STOP called and the final pose satisfies the success rule;
//   SPL     = S * l / max(p, l), l = d_0 (geodesic start -> goal region), p = path length;
//   SoftSPL = max(0, 1 - d_T / d_0) * d_0 / max(d_0, p) (no STOP needed);
//   DTG     = d_T, the final geodesic distance to the goal region.
// Turns add nothing to p; a blocked forward step adds nothing (no sliding).
//
// Example:
//   EpisodeMetrics m = ComputeMetrics({.success = true, .d0_m = 4, .dtg_m = 0, .path_m = 5});
#pragma once

#include <string>
#include <vector>

namespace reasonnavi::sim {

struct MetricInputs {
  bool success = false;  // Already includes "STOP was called".
  double d0_m = 0.0;     // Geodesic distance at the start.
  double dtg_m = 0.0;    // Geodesic distance at the end (DTG).
  double path_m = 0.0;   // Realised path length.
};

struct EpisodeMetrics {
  double success = 0.0;
  double spl = 0.0;
  double soft_spl = 0.0;
  double dtg_m = 0.0;
};

// d0 == 0 gives SPL = S and SoftSPL = 1 when dT == 0 (else 0). Infinite dT gives SoftSPL 0.
EpisodeMetrics ComputeMetrics(const MetricInputs& in);

// Mean of each metric over episodes (0 episodes -> all 0).
struct MetricSummary {
  int episodes = 0;
  double success_rate = 0.0;
  double spl = 0.0;
  double soft_spl = 0.0;
  double dtg_m = 0.0;  // Mean of finite DTGs.
  double mean_steps = 0.0;
  double mean_collisions = 0.0;
};

}  // namespace reasonnavi::sim
