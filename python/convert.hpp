// Conversions between numpy arrays and jampack's containers for the Python module: input arrays
// are checked (shape, a real numeric dtype, finite values) with messages that name the argument;
// output arrays are views of the C++ result (no copy), kept alive by the Python object that owns it.
#pragma once
#include <pybind11/numpy.h>
#include <omp.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace jampack::python {

namespace py = pybind11;

// A (rows, cols) (cols > 0) or (rows,) (cols == 0) array of a real numeric dtype as float64, C order;
// InputError naming `what` otherwise. rows < 0: any number of rows.
py::array_t<double, py::array::c_style> as_float_array(const py::handle& obj, const std::string& what, long rows, long cols);
// The same for integers (int64); a float array is refused.
py::array_t<std::int64_t, py::array::c_style> as_int_array(const py::handle& obj, const std::string& what, long rows);

// A read-only numpy view of `data` (shape `shape`), owned by `owner`.
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, const py::handle& owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = step;
    step *= shape[k];
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// OpenMP's thread count for one call: `threads` if > 0 (every pass of a computation, as the CLI's
// --threads), the default restored after.
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : saved_(omp_get_max_threads()), set_(threads > 0) {
    if (set_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (set_) omp_set_num_threads(saved_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int saved_;
  bool set_;
};

}  // namespace jampack::python
