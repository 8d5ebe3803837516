// Private to the reasonnavi Python module: the pieces each bindings_*.cpp registers, and the
// conversion of a reasonnavi Error into the Python exception of its code.
#pragma once

#include <pybind11/pybind11.h>

#include <utility>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::python {

// Creates reasonnavi.Error and one subclass per ErrorCode (ValueError, LookupError and
// PermissionError are also bases of the matching ones).
void RegisterErrors(pybind11::module_& m);
// Raises the Python exception of `error.code` with `error.message` as its text.
[[noreturn]] void Raise(const Error& error);

// The value of `result`, or the exception of its error.
template <typename T>
T Unwrap(Result<T> result) {
  if (!result.has_value()) Raise(result.error());
  return std::move(result).value();
}
inline void Check(const Status& status) {
  if (!status.has_value()) Raise(status.error());
}

void RegisterCore(pybind11::module_& m);    // Geometry, grids, observations, actions.
void RegisterSim(pybind11::module_& m);     // Scene, World, Episode, EpisodeResult.
void RegisterDeploy(pybind11::module_& m);  // Bundle, Navigator and their records.

}  // namespace reasonnavi::python
