// The jampack Python module: a thin client of the same library objects as the command line
// (DESIGN.md). Box and Snapshot are jampack's own types; read and write are core/io; the analyses
// are the compute objects of analysis/ (python/analysis_bindings.cpp). Errors map to Python
// exceptions carrying jampack's message: InputError (a ValueError), NumericalError
// (ArithmeticError), ResourceError (MemoryError), CheckFailed (RuntimeError), OutputError (OSError).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/snapshot_io.hpp"
#include "python/convert.hpp"
#include "python/snapshot_bindings.hpp"

namespace jampack::python {

void bind_errors(py::module_& m) {
  static py::exception<InputError> input(m, "InputError", PyExc_ValueError);
  static py::exception<NumericalError> numerical(m, "NumericalError", PyExc_ArithmeticError);
  static py::exception<ResourceError> resource(m, "ResourceError", PyExc_MemoryError);
  static py::exception<CheckFailed> check(m, "CheckFailed", PyExc_RuntimeError);
  static py::exception<OutputError> output(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {  // ParameterError included
      PyErr_SetString(input.ptr(), e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical.ptr(), e.what());
    } catch (const ResourceError& e) {
      PyErr_SetString(resource.ptr(), e.what());
    } catch (const CheckFailed& e) {
      PyErr_SetString(check.ptr(), e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(output.ptr(), e.what());
    }
  });
}

void bind_box(py::module_& m) {
  py::class_<Box>(m, "Box",
                  "A periodic (triclinic) cell: r = origin + H s, H's columns the cell vectors a, b, c in LAMMPS's "
                  "restricted form (upper triangular, positive diagonal).")
      .def(py::init([](const py::object& matrix, const py::object& origin) {
             const auto H = as_float_array(matrix, "Box matrix", 3, 3);
             const auto o = as_float_array(origin, "Box origin", 3, 0);
             Eigen::Matrix3d Hm;
             for (int i = 0; i < 3; ++i)
               for (int j = 0; j < 3; ++j) Hm(i, j) = H.at(i, j);
             return Box::from_matrix(Eigen::Vector3d(o.at(0), o.at(1), o.at(2)), Hm, "Box matrix");
           }),
           py::arg("matrix"), py::arg("origin") = py::make_tuple(0.0, 0.0, 0.0))
      .def_static("from_lammps", &Box::from_lammps, py::arg("xlo"), py::arg("xhi"), py::arg("ylo"), py::arg("yhi"),
                  py::arg("zlo"), py::arg("zhi"), py::arg("xy") = 0.0, py::arg("xz") = 0.0, py::arg("yz") = 0.0,
                  py::arg("where") = "box", "From LAMMPS bounds and tilt factors.")
      .def_property_readonly("matrix", [](const Box& b) { return Eigen::Matrix3d(b.matrix()); },
                             "3x3, columns the cell vectors a, b, c")
      .def_property_readonly("origin", [](const Box& b) { return Eigen::Vector3d(b.origin()); })
      .def_property_readonly("volume", &Box::volume)
      .def_property_readonly("lengths", [](const Box& b) { return py::make_tuple(b.lx(), b.ly(), b.lz()); },
                             "lx, ly, lz")
      .def_property_readonly("tilts", [](const Box& b) { return py::make_tuple(b.xy(), b.xz(), b.yz()); },
                             "xy, xz, yz")
      .def_property_readonly("perpendicular_widths", [](const Box& b) { return Eigen::Vector3d(b.perpendicular_widths()); })
      .def("__repr__", [](const Box& b) {
        return fmt::format("jampack.Box(lx={:.6g}, ly={:.6g}, lz={:.6g}, xy={:.6g}, xz={:.6g}, yz={:.6g}, origin=({:.6g}, "
                           "{:.6g}, {:.6g}))",
                           b.lx(), b.ly(), b.lz(), b.xy(), b.xz(), b.yz(), b.xlo(), b.ylo(), b.zlo());
      });
}

std::shared_ptr<Snapshot> make_snapshot(const py::object& positions, const Box& box, const py::object& radii,
                                        const py::object& ids) {
  const auto x = as_float_array(positions, "positions", -1, 3);
  const auto n = static_cast<std::size_t>(x.shape(0));
  auto s = std::make_shared<Snapshot>();
  s->box = box;
  s->particles.resize(n);
  std::copy(x.data(), x.data() + 3 * n, s->particles.position.begin());
  if (!radii.is_none()) {
    const auto r = as_float_array(radii, "radii", static_cast<long>(n), 0);
    s->particles.radius.assign(r.data(), r.data() + n);
  }
  if (!ids.is_none()) {
    const auto i = as_int_array(ids, "ids", static_cast<long>(n));
    s->particles.id.assign(i.data(), i.data() + n);
  }
  io::validate_snapshot(*s, "the snapshot's arrays");
  return s;
}

std::shared_ptr<const Snapshot> snapshot_argument(const py::object& first, const py::object& positions,
                                                  const py::object& radii) {
  if (py::isinstance<Snapshot>(first)) {
    if (!positions.is_none() || !radii.is_none())
      throw InputError("compute: give a jampack.Snapshot alone, or a jampack.Box with positions (and radii)");
    return first.cast<std::shared_ptr<Snapshot>>();
  }
  if (!py::isinstance<Box>(first))
    throw InputError(fmt::format("compute: expected a jampack.Snapshot or a jampack.Box with positions, got {}",
                                 py::str(py::type::of(first)).cast<std::string>()));
  if (positions.is_none()) throw InputError("compute: a jampack.Box needs its positions, an (N, 3) array");
  return make_snapshot(positions, first.cast<Box>(), radii, py::none());
}

void bind_snapshot(py::module_& m) {
  py::class_<Snapshot, std::shared_ptr<Snapshot>>(m, "Snapshot",
                                                  "One frame: a box and its particles. The arrays are read-only views "
                                                  "of the snapshot's data.")
      .def(py::init(&make_snapshot), py::arg("positions"), py::arg("box"), py::arg("radii") = py::none(),
           py::arg("ids") = py::none())
      .def_property_readonly("positions", [](const py::object& self) {
        const Snapshot& s = self.cast<const Snapshot&>();
        return view(s.particles.position.data(), {static_cast<py::ssize_t>(s.particles.size()), 3}, self);
      }, "(N, 3) float64")
      .def_property_readonly("radii", [](const py::object& self) -> py::object {
        const Snapshot& s = self.cast<const Snapshot&>();
        if (!s.particles.has_radius()) return py::none();
        return view(s.particles.radius.data(), {static_cast<py::ssize_t>(s.particles.size())}, self);
      }, "(N,) float64, or None")
      .def_property_readonly("ids", [](const py::object& self) {
        const Snapshot& s = self.cast<const Snapshot&>();
        return view(s.particles.id.data(), {static_cast<py::ssize_t>(s.particles.size())}, self);
      }, "(N,) int64")
      .def_property_readonly("velocities", [](const py::object& self) -> py::object {
        const Snapshot& s = self.cast<const Snapshot&>();
        if (!s.particles.has_velocity()) return py::none();
        return view(s.particles.velocity.data(), {static_cast<py::ssize_t>(s.particles.size()), 3}, self);
      }, "(N, 3) float64, or None")
      .def_property_readonly("box", [](const Snapshot& s) { return s.box; })
      .def_property_readonly("step", [](const Snapshot& s) { return s.step; })
      .def_property_readonly("time", [](const Snapshot& s) { return s.time; })
      .def_property_readonly("periodic", [](const Snapshot& s) { return py::make_tuple(s.periodic[0], s.periodic[1], s.periodic[2]); })
      .def("__len__", [](const Snapshot& s) { return s.particles.size(); })
      .def("__repr__", [](const Snapshot& s) {
        return fmt::format("jampack.Snapshot(N={}, step={}, radii={})", s.particles.size(), s.step,
                           s.particles.has_radius() ? "yes" : "no");
      });

  m.def("read", [](const std::string& path, long frame) {
          io::ReadOptions o;
          o.frame = frame;
          // The GIL is kept: Debian's HDF5 is not thread-safe, and h5py in another thread uses the same library.
          return std::make_shared<Snapshot>(io::read_snapshot(path, o));
        },
        py::arg("path"), py::arg("frame") = -1,
        "A frame of a LAMMPS dump or data file, H5MD or extended XYZ (the format from the extension; "
        "frame 0-based, negative from the end).");
  m.def("write", [](const std::string& path, const Snapshot& s) {
          Provenance p;
          p.command_line = "jampack.write (Python)";
          io::write_snapshot(path, s, p);  // the GIL kept, as in read
        },
        py::arg("path"), py::arg("snapshot"),
        "Writes the snapshot in the format of the extension (.data, .dump/.lammpstrj, .h5/.h5md, .xyz; .gz for "
        "text), via a temporary renamed into place.");
}

}  // namespace jampack::python

namespace {
// For the module's tests: throws jampack's error `kind` with `message` through the translator (the
// one error a caller cannot provoke, CheckFailed, needs a fast kernel that disagrees with its twin).
void raise_for_test(const std::string& kind, const std::string& message) {
  if (kind == "InputError") throw jampack::InputError(message);
  if (kind == "NumericalError") throw jampack::NumericalError(message);
  if (kind == "ResourceError") throw jampack::ResourceError(message);
  if (kind == "CheckFailed") throw jampack::CheckFailed(message);
  if (kind == "OutputError") throw jampack::OutputError(message);
  throw jampack::InputError("_raise_for_test: unknown kind '" + kind + "'");
}
}  // namespace

PYBIND11_MODULE(jampack, m) {
  m.doc() = "jampack: jammed packings of frictional spheres -- structure factor, coordination, g(r), low-q fits";
  m.attr("__version__") = JAMPACK_VERSION;
  jampack::python::bind_errors(m);
  jampack::python::bind_box(m);
  jampack::python::bind_snapshot(m);
  jampack::python::bind_analysis(m);
  jampack::python::bind_run(m);
  m.def("_raise_for_test", &raise_for_test, "for the module's tests only");
}
