# REASONNAVI_MODULES: the modules to build, e.g. -DREASONNAVI_MODULES="core;cache;executor" for
# a robot that only deploys cached decisions (no CGAL, libcurl or cpp-httplib needed). Only the
# selected modules' third-party packages are looked for (cmake/ReasonnaviDependencies.cmake), and
# only their tests and benchmarks are added. A module whose dependency module is not selected
# stops the configure naming both (reasonnavi_add_module).
set(REASONNAVI_MODULES "${REASONNAVI_ALL_MODULES}" CACHE STRING
    "Modules to build, a list out of: ${REASONNAVI_ALL_MODULES}")
foreach(module IN LISTS REASONNAVI_MODULES)
  if(NOT module IN_LIST REASONNAVI_ALL_MODULES)
    message(FATAL_ERROR "REASONNAVI_MODULES: unknown module '${module}' "
                        "(modules: ${REASONNAVI_ALL_MODULES})")
  endif()
endforeach()
if(NOT REASONNAVI_MODULES)
  message(FATAL_ERROR "REASONNAVI_MODULES is empty (modules: ${REASONNAVI_ALL_MODULES})")
endif()
message(STATUS "reasonnavi modules: ${REASONNAVI_MODULES}")
