# Third-party packages, found only for the modules REASONNAVI_MODULES selects (docs/design.md
# §2.1 has who uses what; §10 the install). Each line names the modules that link the package
# (MODULES) and the modules whose tests or benchmarks need it besides (TESTS). For a static
# install the package config re-finds a module's packages (find_dependency) and its .pc file
# lists them (PC: pkg-config names; PC_LIBS: link flags where a package has no usable .pc file);
# a shared install keeps them private.

# reasonnavi_dependency(FIND <find_package args> | PKG <PREFIX> <pkg-config name>
#                       MODULES <modules> [TESTS <modules>] [PC <names>] [PC_LIBS <flags>])
macro(reasonnavi_dependency)
  cmake_parse_arguments(_rn_dep "" "" "FIND;PKG;MODULES;TESTS;PC;PC_LIBS" ${ARGN})
  set(_rn_dep_needed FALSE)
  set(_rn_dep_users "")
  foreach(_rn_dep_module IN LISTS _rn_dep_MODULES)
    if(_rn_dep_module IN_LIST REASONNAVI_MODULES)
      set(_rn_dep_needed TRUE)
      list(APPEND _rn_dep_users ${_rn_dep_module})
    endif()
  endforeach()
  if(REASONNAVI_BUILD_TESTS OR REASONNAVI_BUILD_BENCH)
    foreach(_rn_dep_module IN LISTS _rn_dep_TESTS)
      if(_rn_dep_module IN_LIST REASONNAVI_MODULES)
        set(_rn_dep_needed TRUE)
      endif()
    endforeach()
  endif()
  if(_rn_dep_needed AND _rn_dep_FIND)
    find_package(${_rn_dep_FIND} REQUIRED)
    list(JOIN _rn_dep_FIND " " _rn_dep_config)
    set(_rn_dep_config "FIND ${_rn_dep_config}")
  elseif(_rn_dep_needed)
    find_package(PkgConfig REQUIRED)
    list(GET _rn_dep_PKG 0 _rn_dep_prefix)
    list(GET _rn_dep_PKG 1 _rn_dep_name)
    pkg_check_modules(${_rn_dep_prefix} REQUIRED IMPORTED_TARGET ${_rn_dep_name})
    set(_rn_dep_config "PKG ${_rn_dep_prefix} ${_rn_dep_name}")
  endif()
  foreach(_rn_dep_module IN LISTS _rn_dep_users)
    set_property(GLOBAL APPEND PROPERTY REASONNAVI_PACKAGES_${_rn_dep_module} "${_rn_dep_config}")
    set_property(GLOBAL APPEND PROPERTY REASONNAVI_PC_REQUIRES_${_rn_dep_module} ${_rn_dep_PC})
    set_property(GLOBAL APPEND PROPERTY REASONNAVI_PC_LIBS_${_rn_dep_module} ${_rn_dep_PC_LIBS})
  endforeach()
endmacro()

reasonnavi_dependency(FIND Threads MODULES sim review deploy cli TESTS preprocess reasoning
                      PC_LIBS -pthread)
# opencv4.pc lists every OpenCV library, so the static .pc files name the four used (dnn: the
# executor's ONNX detector).
reasonnavi_dependency(FIND OpenCV 4 COMPONENTS core imgproc imgcodecs dnn
                      MODULES preprocess executor sim
                      PC_LIBS -lopencv_dnn -lopencv_imgcodecs -lopencv_imgproc -lopencv_core)
reasonnavi_dependency(FIND CGAL MODULES preprocess PC_LIBS -lgmp -lmpfr)
reasonnavi_dependency(FIND Eigen3 3.3 NO_MODULE MODULES executor)  # Headers only.
# executor links the libraries of OMPL_LIBRARIES that exist on disk (executor/CMakeLists.txt);
# Debian's ompl.pc names Boost libraries that are not installed and adds -std=c++14.
reasonnavi_dependency(FIND ompl MODULES executor PC_LIBS -lompl)
reasonnavi_dependency(FIND CURL MODULES reasoning PC libcurl)
reasonnavi_dependency(FIND OpenSSL COMPONENTS Crypto MODULES reasoning PC libcrypto)
reasonnavi_dependency(FIND SQLite3 MODULES cache PC sqlite3)
reasonnavi_dependency(FIND nlohmann_json 3 MODULES reasoning sim review deploy cli TESTS preprocess
                      PC nlohmann_json)
reasonnavi_dependency(FIND yaml-cpp MODULES preprocess reasoning PC yaml-cpp)
reasonnavi_dependency(FIND CLI11 MODULES cli TESTS preprocess deploy)
reasonnavi_dependency(PKG DXFLIB dxflib MODULES preprocess PC dxflib)
reasonnavi_dependency(PKG HTTPLIB cpp-httplib MODULES review TESTS reasoning PC cpp-httplib)
