// The `reasonnavi` entry of `reasonnavi eval --agent` (see reasonnavi/deploy/agent_factory.hpp).
#pragma once

#include "eval_agents.hpp"

namespace reasonnavi::cli {

// `reasonnavi eval --agent reasonnavi --reasoner cached|reason|builtin:prior|oracle|noisy:P
//  [--bundle FILE] [--paper-mode] [--category-fallback] [--model M ... (reason)]`.
EvalAgent ReasonNaviEvalAgent();

}  // namespace reasonnavi::cli
