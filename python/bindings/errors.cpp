// orebreak.Error and its subclasses. The library's errors (core/error.hpp) become these with the exit
// code the command line would exit with (`exit_code`) and the same message; an InputError also carries
// `file`, `line` and `key`. Interrupted is also a KeyboardInterrupt: a Ctrl-C that stopped a run at a
// checkpoint reads as one.
#include "bindings.hpp"

#include "core/error.hpp"

#include <exception>

namespace ob::python {

namespace {

/// A new exception class `orebreak.<name>` deriving from `bases` (a tuple of classes).
py::object new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
    const std::string qualified = std::string("orebreak.") + name;
    py::dict attrs;
    attrs["__doc__"] = doc;
    PyObject* cls = PyErr_NewException(qualified.c_str(), bases.ptr(), attrs.ptr());
    if (!cls) throw py::error_already_set();
    py::object c = py::reinterpret_steal<py::object>(cls);
    m.attr(name) = c;
    return c;
}

/// Raises `orebreak.<name>(message)` with its exit_code (and more attributes from `extra`). The class is
/// looked up in the module when raised: the translator cannot hold state.
void raise(const char* name, const Failure& f, const py::dict& extra = {}) {
    const py::object cls = py::module_::import("orebreak._orebreak").attr(name);
    py::object e = cls(f.reason);
    e.attr("exit_code") = f.exit_code;
    for (auto item : extra) e.attr(item.first) = item.second;
    PyErr_SetObject(cls.ptr(), e.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
    const py::object exception = py::module_::import("builtins").attr("Exception");
    const py::object value_error = py::module_::import("builtins").attr("ValueError");
    const py::object os_error = py::module_::import("builtins").attr("OSError");
    const py::object keyboard = py::module_::import("builtins").attr("KeyboardInterrupt");
    const py::object error =
        new_exception(m, "Error", py::make_tuple(exception),
                      "An orebreak error; exit_code is the command line's exit code for it.");
    new_exception(m, "InputError", py::make_tuple(error, value_error),
                  "Bad input (exit code 2); file, line (0: none) and key say where.");
    new_exception(m, "NumericalError", py::make_tuple(error),
                  "The simulation blew up or cannot continue (exit code 3).");
    new_exception(m, "FileError", py::make_tuple(error, os_error),
                  "A file could not be read or written (exit code 4).");
    new_exception(m, "Interrupted", py::make_tuple(error, keyboard),
                  "A run stopped at a checkpoint (Ctrl-C: exit code 130, SIGTERM 143, stop_after_steps 75); "
                  "resumable.");
    py::register_exception_translator([](std::exception_ptr p) {
        if (!p) return;
        try {
            std::rethrow_exception(p);
        } catch (...) {
            const Failure f = current_failure();  // the command line's exit code and message
            if (f.internal) throw;  // pybind11's own translation (RuntimeError, ValueError, ...)
            py::dict extra;
            try {
                std::rethrow_exception(p);
            } catch (const InputError& e) {
                extra["file"] = e.file();
                extra["line"] = e.line();
                extra["key"] = e.key();
            } catch (...) {
            }
            const char* name = f.interrupted                                          ? "Interrupted"
                               : f.exit_code == static_cast<int>(ExitCode::bad_input) ? "InputError"
                               : f.exit_code == static_cast<int>(ExitCode::io_error)  ? "FileError"
                                                                                      : "NumericalError";
            raise(name, f, extra);
        }
    });
}

}  // namespace ob::python
