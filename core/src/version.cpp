#include "reasonnavi/core/version.hpp"

#ifndef REASONNAVI_VERSION_STRING
#error "REASONNAVI_VERSION_STRING must be defined by the build"
#endif

namespace reasonnavi {

std::string_view Version() { return REASONNAVI_VERSION_STRING; }

}  // namespace reasonnavi
