#include "python/convert.hpp"

#include <cmath>
#include <fmt/format.h>

namespace jampack::python {
namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += fmt::format("{}{}", k ? ", " : "", a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void check_shape(const py::array& a, const std::string& what, long rows, long cols) {
  const std::string expected = cols > 0 ? fmt::format("({}, {})", rows < 0 ? "N" : std::to_string(rows), cols)
                                        : fmt::format("({},)", rows < 0 ? "N" : std::to_string(rows));
  const bool ok = cols > 0 ? a.ndim() == 2 && a.shape(1) == cols : a.ndim() == 1;
  if (!ok || (rows >= 0 && a.shape(0) != rows))
    throw InputError(fmt::format("{}: expected an array of shape {}, got shape {}", what, expected, shape_text(a)));
}

}  // namespace

py::array_t<double, py::array::c_style> as_float_array(const py::handle& obj, const std::string& what, long rows, long cols) {
  if (obj.is_none()) throw InputError(fmt::format("{}: expected an array, got None", what));
  const py::array raw = py::array::ensure(obj);
  if (!raw) throw InputError(fmt::format("{}: expected a numeric array", what));
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw InputError(fmt::format("{}: expected a real numeric array (float64), got dtype {}", what,
                                 py::str(raw.dtype()).cast<std::string>()));
  check_shape(raw, what, rows, cols);
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(d[i]))
      throw InputError(fmt::format("{}: element {} is {}; expected finite values", what, i, d[i]));
  return a;
}

py::array_t<std::int64_t, py::array::c_style> as_int_array(const py::handle& obj, const std::string& what, long rows) {
  const py::array raw = py::array::ensure(obj);
  if (!raw) throw InputError(fmt::format("{}: expected an integer array", what));
  const char kind = raw.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw InputError(fmt::format("{}: expected an integer array (int64), got dtype {}", what,
                                 py::str(raw.dtype()).cast<std::string>()));
  check_shape(raw, what, rows, 0);
  return py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(raw);
}

}  // namespace jampack::python
