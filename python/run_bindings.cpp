// jampack.Forces and jampack.run: the DEM side of the library (sim/dem_state.hpp, sim/case_run.hpp),
// the code `jampack forces` and `jampack run` call. The GIL is released while they compute; a
// SIGINT during run writes the checkpoint (as the CLI does) and raises KeyboardInterrupt.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <mutex>
#include <fmt/format.h>
#include <memory>

#include "compare/case_run_checks.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"
#include "sim/case_run.hpp"
#include "sim/dem_state.hpp"
#include "python/convert.hpp"
#include "python/snapshot_bindings.hpp"

namespace jampack::python {
namespace {

struct ForcesResult {
  sim::StateForces f;
  std::vector<std::int64_t> ids;
};

// A view of a per-particle array of `per` values each, checked against the particle count.
template <typename T>
py::array per_particle(const std::vector<T>& v, std::size_t n, std::vector<py::ssize_t> shape, std::size_t per,
                       const py::handle& owner, const char* what) {
  if (v.size() != n * per) throw std::logic_error(fmt::format("Forces: {} holds {} values for {} particles", what, v.size(), n));
  return view(v.data(), std::move(shape), owner);
}

class Forces {
 public:
  Forces(std::string case_file, std::string kernel, double skin, int threads, const std::string& springs)
      : case_file_(std::move(case_file)), scene_(read_scene(case_file_)), kernel_(std::move(kernel)), skin_(skin),
        threads_(threads), springs_(springs == "state" ? sim::Springs::of_state : sim::Springs::zero) {
    if (springs != "zero" && springs != "state")
      throw InputError(fmt::format("Forces: springs '{}': expected 'zero' (LAMMPS setup) or 'state' (the snapshot's own)",
                                   springs));
    if (kernel_ != "fast" && kernel_ != "reference")
      throw InputError(fmt::format("Forces: kernel '{}': expected 'fast' or 'reference'", kernel_));
    if (!(skin_ >= 0)) throw InputError(fmt::format("Forces: skin = {}: expected a length > 0 (or 0: 0.1 diameter)", skin_));
    if (threads_ < 0) throw InputError(fmt::format("Forces: threads = {}: expected >= 1, or 0 for all", threads_));
  }
  std::shared_ptr<ForcesResult> compute(const Snapshot& s) const {
    const sim::DemState d = sim::dem_state_of(s, scene_, case_file_, "the snapshot");
    auto r = std::make_shared<ForcesResult>();
    if (springs_ == sim::Springs::of_state && d.snapshot.contact_history.empty() && d.snapshot.wall_history.empty() &&
        d.snapshot.particles.size() > 0)
      throw InputError("Forces(springs='state'): the snapshot carries no springs (read a run's final.h5 or checkpoint.h5)");
    r->f = sim::forces_of_state(d, kernel_, skin_, threads_, true, "the snapshot", springs_);
    r->ids = d.snapshot.particles.id;
    return r;
  }

 private:
  std::string case_file_;
  Scene scene_;
  std::string kernel_;
  double skin_;
  int threads_;
  sim::Springs springs_;
};

// The signal handlers of the Python process, kept across a run (which installs its own).
class SavedSignalHandlers {
 public:
  SavedSignalHandlers() {
    for (int k = 0; k < 4; ++k) ::sigaction(signals_[k], nullptr, &saved_[k]);
  }
  ~SavedSignalHandlers() {
    for (int k = 0; k < 4; ++k) ::sigaction(signals_[k], &saved_[k], nullptr);
  }
  SavedSignalHandlers(const SavedSignalHandlers&) = delete;
  SavedSignalHandlers& operator=(const SavedSignalHandlers&) = delete;

 private:
  const int signals_[4] = {SIGINT, SIGTERM, SIGHUP, SIGXFSZ};
  struct sigaction saved_[4] {};
};

// One jampack.run at a time per process: the signal handlers and the deferred signal are the process's.
std::mutex run_mutex;

}  // namespace

void bind_run(py::module_& m) {
  py::class_<ForcesResult, std::shared_ptr<ForcesResult>>(m, "ForcesResult",
                                                          "Forces of a state (springs as the Forces object says), in the snapshot's order.")
      .def_property_readonly("force", [](const py::object& self) {
        const auto& r = self.cast<const ForcesResult&>();
        return per_particle(r.f.forces.force, r.ids.size(), {static_cast<py::ssize_t>(r.ids.size()), 3}, 3, self, "force");
      }, "(N, 3): pair, wall and gravity forces")
      .def_property_readonly("torque", [](const py::object& self) {
        const auto& r = self.cast<const ForcesResult&>();
        return per_particle(r.f.forces.torque, r.ids.size(), {static_cast<py::ssize_t>(r.ids.size()), 3}, 3, self, "torque");
      })
      .def_property_readonly("contacts", [](const py::object& self) {
        const auto& r = self.cast<const ForcesResult&>();
        return per_particle(r.f.forces.contacts, r.ids.size(), {static_cast<py::ssize_t>(r.ids.size())}, 1, self, "contacts");
      }, "(N,): contacts per particle")
      .def_property_readonly("particle_virial", [](const py::object& self) {
        const auto& r = self.cast<const ForcesResult&>();
        return per_particle(r.f.forces.particle_virial, r.ids.size(), {static_cast<py::ssize_t>(r.ids.size()), 3, 3}, 9, self,
                            "particle_virial");
      }, "(N, 3, 3): each particle's share of the pair virial, W_ab = sum r_a F_b")
      .def_property_readonly("stress", [](const ForcesResult& r) { return r.f.pressure; },
                             "(3, 3): the pressure tensor (K + W) / V, K with rotation (LAMMPS temp/sphere)")
      .def_property_readonly("virial", [](const ForcesResult& r) { return r.f.forces.virial; }, "(3, 3): pair virial")
      .def_property_readonly("n_contacts", [](const ForcesResult& r) { return r.f.forces.n_contacts; })
      .def_property_readonly("kernel", [](const ForcesResult& r) { return r.f.kernel_description; });

  py::class_<Forces>(m, "Forces",
                     "The contact law of a case file ([interaction], [particles], [run]; [walls], [gravity]) applied to a "
                     "snapshot: forces, torques and stress, as `jampack forces`: of its first contact step (springs='zero'), or "
                     "with the springs the snapshot carries (springs='state': a run's final.h5).")
      .def(py::init<std::string, std::string, double, int, std::string>(), py::arg("case"), py::arg("kernel") = "reference",
           py::arg("skin") = 0.0, py::arg("threads") = 0, py::arg("springs") = "zero")
      .def("compute", [](const Forces& f, const py::object& first, const py::object& positions, const py::object& radii) {
             const auto snap = snapshot_argument(first, positions, radii);
             py::gil_scoped_release release;
             return f.compute(*snap);
           },
           py::arg("snapshot"), py::arg("positions") = py::none(), py::arg("radii") = py::none());

  m.def("run", [](const std::string& case_file, const std::string& out_dir, int threads, const py::object& restart,
                  const std::string& kernel, bool check, bool overwrite) {
          sim::CaseRunOptions o;
          o.case_file = case_file;
          o.output_dir = out_dir;
          o.restart = restart.is_none() ? std::string() : restart.cast<std::string>();
          if (kernel != "fast" && kernel != "reference")
            throw InputError(fmt::format("run: kernel '{}': expected 'fast' or 'reference'", kernel));
          if (threads < 0) throw InputError(fmt::format("run: threads = {}: expected >= 1, or 0 for all", threads));
          o.kernel = kernel;
          o.threads = threads;
          o.check = check;
          o.overwrite = overwrite;
          o.output_name = "out_dir";
          o.restart_name = "restart";
          o.overwrite_name = "overwrite=True";
          Provenance prov;
          prov.command_line = fmt::format("jampack.run('{}', '{}', threads={}{}) (Python)", case_file, out_dir, threads,
                                          o.restart.empty() ? "" : ", restart='" + o.restart + "'");
          std::unique_lock<std::mutex> one(run_mutex, std::try_to_lock);
          if (!one.owns_lock()) throw CheckFailed("jampack.run: another jampack.run is running in this process; run one at a time");
          sim::CaseRunResult r;
          {
            const SavedSignalHandlers keep;
            const ThreadScope scope(threads);  // the run sets OpenMP's default to its threads
            // From here a SIGINT is the run's (deferred: the run checkpoints at its first step and stops),
            // not Python's, which would only be seen after the run.
            io::clear_deferred_signal();
            io::install_deferred_signals();
            py::gil_scoped_release release;
            r = sim::run_case(o, compare::case_run_checks(), prov);
          }
          if (!r.completed) {
            const std::string message = fmt::format("jampack.run stopped by signal {}; checkpoint {} written: continue "
                                                    "with restart='{}'", r.signal, r.checkpoint, r.checkpoint);
            PyErr_SetString(r.signal == SIGINT ? PyExc_KeyboardInterrupt : PyExc_SystemExit, message.c_str());
            throw py::error_already_set();
          }
          py::dict d;
          d["particles"] = r.particles, d["stages"] = r.stages, d["steps"] = r.steps, d["phi"] = r.phi, d["Z"] = r.z;
          d["P"] = r.pressure, d["seconds"] = r.seconds, d["checkpoint"] = r.checkpoint;
          return d;
        },
        py::arg("case"), py::arg("out_dir"), py::arg("threads") = 0, py::arg("restart") = py::none(),
        py::arg("kernel") = "fast", py::arg("check") = true, py::arg("overwrite") = false,
        "The CLI's `jampack run CASE -o OUT_DIR`: the same files (thermo.csv, final.h5, final.data, run.log, "
        "checkpoint.h5, snapshots.h5). Returns N, stages, steps, phi, Z, P, seconds. A SIGINT writes the checkpoint "
        "and raises KeyboardInterrupt; continue with restart=OUT_DIR/checkpoint.h5.");
}

}  // namespace jampack::python
