#include "python_context.hpp"

#include <pybind11/pybind11.h>

#include <thread>

namespace py = pybind11;

namespace skelnav::python {

bool check_python_signals(CancelFlag& flag) {
  if (PyErr_CheckSignals() != 0) {
    flag.cancelled.store(true);
    return true;
  }
  return flag.cancelled.load();
}

RunContext python_run_context(int threads, std::shared_ptr<CancelFlag> flag) {
  RunContext ctx;
  ctx.threads = threads;
  const std::thread::id caller = std::this_thread::get_id();
  ctx.progress = [flag, caller](std::string_view, double) {
    if (flag->cancelled.load()) return false;
    if (std::this_thread::get_id() != caller) return true;
    py::gil_scoped_acquire gil;
    return !check_python_signals(*flag);
  };
  return ctx;
}

void raise_cancelled() {
  if (PyErr_Occurred()) throw py::error_already_set();
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

}  // namespace skelnav::python
