// Private: episode builders that also return the goal's geodesic field (avoids recomputing it).
#pragma once

#include "reasonnavi/sim/episodes.hpp"

namespace reasonnavi::sim {

Result<Episode> GenerateEpisodeWithField(const World& world, const EpisodeConfig& config, int index,
                                         DistanceField* field);
Result<Episode> FixedEpisodeWithField(const World& world, const EpisodeConfig& config,
                                      int fixed_index, DistanceField* field);

}  // namespace reasonnavi::sim
