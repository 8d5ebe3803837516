# The `reasonnavi` Python module (pybind11 from Debian's pybind11-dev; docs/design.md §3.9).
# Built when pybind11 is found (REASONNAVI_PYTHON, default ON then) and the deploy module is part
# of the build. The interpreter defaults to /usr/bin/python3 where it exists, because Debian's
# python3-numpy and python3-pytest live there; pass -DPython_EXECUTABLE=... for another one (the
# module is built for exactly that interpreter's ABI).
if(NOT TARGET reasonnavi_deploy)
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter of the reasonnavi module")
endif()
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(REASONNAVI_PYTHON "Build the reasonnavi Python module (needs pybind11-dev)" ${pybind11_FOUND})
if(NOT REASONNAVI_PYTHON)
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "REASONNAVI_PYTHON is ON but pybind11 was not found for ${Python_EXECUTABLE} "
                      "(Debian: apt install python3-pybind11 pybind11-dev; or -DREASONNAVI_PYTHON=OFF)")
endif()

pybind11_add_module(reasonnavi_python MODULE NO_EXTRAS bindings.cpp bindings_errors.cpp bindings_sim.cpp
                    bindings_deploy.cpp)
set_target_properties(reasonnavi_python PROPERTIES OUTPUT_NAME reasonnavi
                                                   LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(reasonnavi_python PRIVATE reasonnavi::deploy)
reasonnavi_target_options(reasonnavi_python)
# The stub file sits next to the module, in the build tree and in the install tree.
configure_file(reasonnavi.pyi ${CMAKE_CURRENT_BINARY_DIR}/reasonnavi.pyi COPYONLY)

# Where the module is installed, relative to the prefix: the interpreter's platlib for the
# posix_prefix scheme, with Debian's dist-packages (on Debian's sys.path under /usr/local and /usr).
if(NOT DEFINED REASONNAVI_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
            "import sys, sysconfig; p = sysconfig.get_path('platlib', 'posix_prefix', {'platbase': '', 'base': ''}).lstrip('/'); print(p.replace('site-packages', 'dist-packages') if any(s.endswith('dist-packages') for s in sys.path) else p)"
    OUTPUT_VARIABLE _rn_python_dir OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(REASONNAVI_PYTHON_INSTALL_DIR ${_rn_python_dir} CACHE STRING
      "Install directory of the reasonnavi Python module, relative to CMAKE_INSTALL_PREFIX")
endif()
# With shared module libraries the installed module finds them relative to itself.
if(NOT CMAKE_INSTALL_RPATH)
  reasonnavi_relative_install_path(_rn_python_to_lib ${REASONNAVI_PYTHON_INSTALL_DIR} ${CMAKE_INSTALL_LIBDIR})
  set_target_properties(reasonnavi_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_rn_python_to_lib}")
endif()
install(TARGETS reasonnavi_python LIBRARY DESTINATION ${REASONNAVI_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES reasonnavi.pyi DESTINATION ${REASONNAVI_PYTHON_INSTALL_DIR} COMPONENT python)

# pytest over tests/python, with the module from this build tree and the CLI next to it.
if(REASONNAVI_BUILD_TESTS AND TARGET reasonnavi)
  add_test(NAME python_bindings
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings PROPERTIES
    LABELS integration
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};REASONNAVI_CLI=$<TARGET_FILE:reasonnavi>;REASONNAVI_SOURCE_DIR=${PROJECT_SOURCE_DIR};REASONNAVI_BUILD_DIR=${PROJECT_BINARY_DIR};REASONNAVI_PYTHON_INSTALL_DIR=${REASONNAVI_PYTHON_INSTALL_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};PYTHONDONTWRITEBYTECODE=1")
endif()
