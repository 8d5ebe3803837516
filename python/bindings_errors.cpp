// reasonnavi errors as Python exceptions: reasonnavi.Error (a RuntimeError) with a `code`
// attribute, and one subclass per ErrorCode. The exception's text is Error::message unchanged.
#include <pybind11/pybind11.h>

#include <array>
#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace reasonnavi::python {
namespace {

struct ErrorClass {
  ErrorCode code;
  const char* name;
  const char* extra_base;  // A builtin exception it also derives from, or nullptr.
};

constexpr std::array<ErrorClass, 9> kErrorClasses = {{
    {ErrorCode::kInvalidArgument, "InvalidArgumentError", "ValueError"},
    {ErrorCode::kNotFound, "NotFoundError", "LookupError"},
    {ErrorCode::kFailedPrecondition, "FailedPreconditionError", nullptr},
    {ErrorCode::kUnavailable, "UnavailableError", nullptr},
    {ErrorCode::kDeadlineExceeded, "DeadlineExceededError", nullptr},
    {ErrorCode::kResourceExhausted, "ResourceExhaustedError", nullptr},
    {ErrorCode::kPermissionDenied, "PermissionDeniedError", "PermissionError"},
    {ErrorCode::kDataLoss, "DataLossError", nullptr},
    {ErrorCode::kInternal, "InternalError", nullptr},
}};

// The classes (indexed like kErrorClasses). Each holds one reference that is never released, so
// nothing is decref'd after the interpreter has shut down.
std::array<py::handle, kErrorClasses.size()>& Classes() {
  static std::array<py::handle, kErrorClasses.size()> classes;
  return classes;
}

}  // namespace

void RegisterErrors(py::module_& m) {
  const py::module_ builtins = py::module_::import("builtins");
  const py::object type = builtins.attr("type");
  py::dict base_ns;
  base_ns["__doc__"] =
      "A reasonnavi error. `code` is the error code's name (e.g. 'not_found'); str(e) is the "
      "message, which names the file, field or value at fault.";
  base_ns["__module__"] = "reasonnavi";
  const py::object base = type("Error", py::make_tuple(builtins.attr("RuntimeError")), base_ns);
  m.attr("Error") = base;
  for (std::size_t i = 0; i < kErrorClasses.size(); ++i) {
    const ErrorClass& c = kErrorClasses[i];
    py::dict ns;
    ns["code"] = std::string(ErrorCodeName(c.code));
    ns["__module__"] = "reasonnavi";
    ns["__doc__"] = "reasonnavi.Error with code '" + std::string(ErrorCodeName(c.code)) + "'.";
    const py::tuple bases = c.extra_base != nullptr
                                ? py::make_tuple(base, builtins.attr(c.extra_base))
                                : py::make_tuple(base);
    Classes()[i] = type(c.name, bases, ns).release();
    m.attr(c.name) = Classes()[i];
  }
}

void Raise(const Error& error) {
  for (std::size_t i = 0; i < kErrorClasses.size(); ++i) {
    if (kErrorClasses[i].code == error.code) {
      PyErr_SetString(Classes()[i].ptr(), error.message.c_str());
      throw py::error_already_set();
    }
  }
  PyErr_SetString(PyExc_RuntimeError, ToString(error).c_str());
  throw py::error_already_set();
}

}  // namespace reasonnavi::python
