// The `reasonnavi` entry of `reasonnavi eval --agent` (see reasonnavi_agent.hpp).
#pragma once

#include "eval_agents.hpp"

namespace reasonnavi::cli {

// `reasonnavi eval --agent reasonnavi --reasoner oracle|noisy:P|builtin:prior [--paper-mode]`.
EvalAgent ReasonNaviEvalAgent();

}  // namespace reasonnavi::cli
