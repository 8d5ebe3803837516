// The `reasonnavi` entry of `reasonnavi eval --agent` (see reasonnavi/deploy/agent_factory.hpp).
#pragma once

#include "eval_agents.hpp"

namespace reasonnavi::cli {

// `reasonnavi eval --agent reasonnavi --reasoner cached|builtin:prior|oracle|noisy:P
//  [--bundle FILE] [--paper-mode]`.
EvalAgent ReasonNaviEvalAgent();

}  // namespace reasonnavi::cli
