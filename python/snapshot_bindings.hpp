// The Python module's core types: jampack.Box, jampack.Snapshot, read, write, the error classes.
#pragma once
#include <pybind11/pybind11.h>

#include <memory>

#include "core/particles.hpp"

namespace jampack::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_box(py::module_& m);
void bind_snapshot(py::module_& m);
void bind_analysis(py::module_& m);  // python/analysis_bindings.cpp
void bind_run(py::module_& m);       // python/run_bindings.cpp

// What a compute(...) was given: a jampack.Snapshot, or (box, positions[, radii]) arrays from
// another tool. The snapshot is validated as a file's would be (io::validate_snapshot).
std::shared_ptr<const Snapshot> snapshot_argument(const py::object& first, const py::object& positions,
                                                  const py::object& radii);

// A Snapshot from arrays: positions (N, 3), radii (N,) or None, ids (N,) or None (1..N).
std::shared_ptr<Snapshot> make_snapshot(const py::object& positions, const Box& box, const py::object& radii,
                                        const py::object& ids);

}  // namespace jampack::python
