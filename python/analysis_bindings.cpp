// jampack.StructureFactor, Coordination, RDF, fit_low_q, prepeak: the compute objects of analysis/
// and core/sq_fit.hpp, the same code `jampack sq`, `coord`, `rdf`, `fit` and `prepeak` run (their
// results equal the CLI's bit for bit: tests/python/test_module.py). The GIL is released while
// they compute; OpenMP threads as the CLI (threads = 0: all).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <memory>
#include <optional>

#include "analysis/coordination.hpp"
#include "analysis/rdf.hpp"
#include "analysis/structure_factor.hpp"
#include "core/sq_fit.hpp"
#include "python/convert.hpp"
#include "python/snapshot_bindings.hpp"

namespace jampack::python {
namespace {

std::pair<double, double> required_range(const py::object& r, const std::string& what) {
  if (r.is_none()) throw InputError(fmt::format("{}: expected (q_min, q_max), got None", what));
  const auto a = as_float_array(r, what, 2, 0);
  return {a.at(0), a.at(1)};
}

std::optional<std::pair<double, double>> range_argument(const py::object& r, const std::string& what) {
  if (r.is_none()) return std::nullopt;
  const auto a = as_float_array(r, what, 2, 0);
  return std::make_pair(a.at(0), a.at(1));
}

analysis::Method method_argument(const std::string& name, const std::string& what) {
  return analysis::parse_method(name, what);
}

// The bins of (q, S, S_sem) arrays, as read_binned_sq reads a CSV; n_vectors 2 per bin when not given
// (a bin with a standard error holds more than one independent vector).
std::vector<SqBin> bins_argument(const py::object& q, const py::object& S, const py::object& S_sem,
                                 const py::object& n_vectors) {
  const auto qa = as_float_array(q, "q", -1, 0);
  const long n = static_cast<long>(qa.shape(0));
  const auto Sa = as_float_array(S, "S", n, 0);
  const auto ea = as_float_array(S_sem, "S_sem", n, 0);
  std::vector<SqBin> bins(static_cast<std::size_t>(n));
  std::optional<py::array_t<std::int64_t, py::array::c_style>> nv;
  if (!n_vectors.is_none()) nv = as_int_array(n_vectors, "n_vectors", n);
  for (long k = 0; k < n; ++k)
    bins[static_cast<std::size_t>(k)] = {qa.at(k), Sa.at(k), ea.at(k), nv ? static_cast<long>(nv->at(k)) : 2};
  return bins;
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

Provenance python_provenance(const std::string& call) {
  Provenance p;
  p.command_line = call;
  return p;
}

// One member of every element of `items` as a new numpy array (the results store structs, not columns).
template <typename Item, typename T>
py::array_t<T> column(const std::vector<Item>& items, T Item::*member) {
  py::array_t<T> a(static_cast<py::ssize_t>(items.size()));
  for (std::size_t k = 0; k < items.size(); ++k) a.mutable_at(k) = items[k].*member;
  return a;
}

}  // namespace

void bind_analysis(py::module_& m) {
  // ---- structure factor ----
  py::class_<analysis::StructureFactorResult, std::shared_ptr<analysis::StructureFactorResult>>(
      m, "StructureFactorResult", "Binned S(q) (the rows of `jampack sq`'s CSV) and every vector's S.")
      .def_property_readonly("q", [](const analysis::StructureFactorResult& r) { return column(r.bins, &SqBin::q_mean); }, "mean |q| of each bin's vectors")
      .def_property_readonly("S", [](const analysis::StructureFactorResult& r) { return column(r.bins, &SqBin::S_mean); })
      .def_property_readonly("S_sem", [](const analysis::StructureFactorResult& r) { return column(r.bins, &SqBin::S_sem); }, "standard error over the bin's independent vectors (0 for one vector)")
      .def_property_readonly("n_vectors", [](const analysis::StructureFactorResult& r) { return column(r.bins, &SqBin::n_vectors); }, "vectors per bin, q and -q counted")
      .def_property_readonly("q_max", [](const analysis::StructureFactorResult& r) { return r.q_max; })
      .def_property_readonly("dq", [](const analysis::StructureFactorResult& r) { return r.dq; })
      .def_property_readonly("n_points", [](const analysis::StructureFactorResult& r) { return r.n_points; })
      .def_property_readonly("attempts", [](const analysis::StructureFactorResult& r) { return r.attempts; })
      .def_property_readonly("check_max_abs_error", [](const analysis::StructureFactorResult& r) { return r.check.max_abs_error; },
                             "the gate: largest |S_fast - S_direct| on the checked vectors")
      .def_property_readonly("check_n_compared", [](const analysis::StructureFactorResult& r) { return r.check.n_compared; })
      .def_property_readonly("predicted_error", [](const analysis::StructureFactorResult& r) { return r.report.predicted_error; })
      .def_property_readonly("provenance", [](const analysis::StructureFactorResult& r) { return r.provenance; })
      .def("per_vector", [](const analysis::StructureFactorResult& r) {
        const analysis::PerVectorRows v = analysis::per_vector_rows(r.vectors, r.S);  // as `jampack sq --per-vector`
        const auto array = [](const auto& x) { return py::array(static_cast<py::ssize_t>(x.size()), x.data()); };
        const py::array h = array(v.h), k = array(v.k), l = array(v.l), qx = array(v.qx), qy = array(v.qy),
                        qz = array(v.qz), q = array(v.q), S = array(v.S);
        py::dict d;
        d["h"] = h, d["k"] = k, d["l"] = l, d["qx"] = qx, d["qy"] = qy, d["qz"] = qz, d["q"] = q, d["S"] = S;
        return d;
      }, "every vector and its negative: dict of arrays h, k, l, qx, qy, qz, q, S");

  py::class_<analysis::StructureFactor>(
      m, "StructureFactor",
      "S(q) = |sum_j exp(-i q.r_j)|^2 / N on the box's reciprocal lattice, 0 < |q| <= qmax, binned by |q| "
      "(dq; None: 2 pi / longest edge). method 'fast' (NUFFT, |error| <= tol per S, gated on `check` vectors) or "
      "'reference' (direct sum). fold M: every vector up to qmax / M, the sub-lattice M (h,k,l) above. "
      "dims 2: q_z = 0 (a bed), optionally the particles of slab (z0, z1). qmax 1 by default (the low-q range); "
      "None: the CLI's default (past the primary peak).")
      .def(py::init([](const py::object& qmax, const py::object& dq, double tol, const std::string& method, int fold,
                       int threads, int dims, const py::object& slab, std::size_t check) {
             analysis::StructureFactorParams p;
             p.q_max = qmax.is_none() ? 0.0 : qmax.cast<double>();
             p.dq = dq.is_none() ? 0.0 : dq.cast<double>();
             if ((!qmax.is_none() && !(p.q_max > 0)) || (!dq.is_none() && !(p.dq > 0)))
               throw InputError(fmt::format("StructureFactor: qmax and dq must be > 0 (or None), got {} and {}",
                                            py::str(qmax).cast<std::string>(), py::str(dq).cast<std::string>()));
             p.tol = tol;
             p.method = method_argument(method, "StructureFactor method");
             p.fold = fold;
             p.threads = threads;
             p.dims = dims;
             p.slab = range_argument(slab, "StructureFactor slab (z0, z1)");
             p.check = check;
             return analysis::StructureFactor(p);
           }),
           py::arg("qmax") = 1.0, py::arg("dq") = py::none(), py::arg("tol") = 1e-6, py::arg("method") = "fast",
           py::arg("fold") = 1, py::arg("threads") = 0, py::arg("dims") = 3, py::arg("slab") = py::none(),
           py::arg("check") = 8)
      .def("compute", [](const analysis::StructureFactor& sq, const py::object& first, const py::object& positions) {
             const auto snap = snapshot_argument(first, positions, py::none());
             std::shared_ptr<analysis::StructureFactorResult> r;
             {
               py::gil_scoped_release release;
               const ThreadScope scope(sq.params().threads);
               r = std::make_shared<analysis::StructureFactorResult>(sq.compute(snap->box, snap->particles, "the snapshot"));
             }
             return r;
           },
           py::arg("snapshot"), py::arg("positions") = py::none(),
           "compute(snapshot) or compute(box, positions)");

  // ---- coordination ----
  py::class_<analysis::CoordinationResult, std::shared_ptr<analysis::CoordinationResult>>(
      m, "CoordinationResult", "Window counts n (rows, len(W)) and c = n / (phi W^3) of each row's particle.")
      .def_property_readonly("n", [](const analysis::CoordinationResult& r) {
        const std::size_t nw = r.counts.count.size();
        py::array_t<std::int64_t> a({r.rows.size(), nw});
        for (std::size_t row = 0; row < r.rows.size(); ++row)
          for (std::size_t k = 0; k < nw; ++k) a.mutable_at(row, k) = r.n(k, row);
        return a;
      })
      .def_property_readonly("c", [](const analysis::CoordinationResult& r) {
        const std::size_t nw = r.c.size();
        py::array_t<double> a({r.rows.size(), nw});
        for (std::size_t row = 0; row < r.rows.size(); ++row)
          for (std::size_t k = 0; k < nw; ++k) a.mutable_at(row, k) = r.c[k][row];
        return a;
      })
      .def_property_readonly("rows", [](const py::object& self) {
        const auto& r = self.cast<const analysis::CoordinationResult&>();
        return view(r.rows.data(), {static_cast<py::ssize_t>(r.rows.size())}, self);
      }, "indices of the particles the rows are for (all, or the slab's)")
      .def_property_readonly("phi", [](const analysis::CoordinationResult& r) { return r.phi; })
      .def_property_readonly("sigma", [](const analysis::CoordinationResult& r) { return r.sigma; })
      .def_property_readonly("mean", [](const analysis::CoordinationResult& r) {
        return column(r.statistics, &analysis::WindowStatistics::mean);
      }, "per W: mean c over the rows")
      .def_property_readonly("std", [](const analysis::CoordinationResult& r) {
        return column(r.statistics, &analysis::WindowStatistics::standard_deviation);
      }, "per W: standard deviation of c over the rows")
      .def_property_readonly("fraction_outside", [](const analysis::CoordinationResult& r) {
        return column(r.statistics, &analysis::WindowStatistics::fraction_outside);
      }, "per W: fraction of rows with |c - 1| > 0.01")
      .def_property_readonly("gate", [](const analysis::CoordinationResult& r) { return r.gate; });

  py::class_<analysis::Coordination>(
      m, "Coordination",
      "Coordination in spherical windows: n_W = other centres within W sigma / 2 (minimum image), exact integers; "
      "c_W = n_W / (phi W^3). sigma None: the mean diameter; phi None: of the packing (or of the slab (z0, z1)).")
      .def(py::init([](const std::vector<double>& W, const py::object& sigma, bool count_self, const std::string& method,
                       int threads, const py::object& phi, const py::object& slab, std::size_t check) {
             analysis::CoordinationParams p;
             p.W = W;
             p.sigma = sigma.is_none() ? 0.0 : sigma.cast<double>();
             p.phi = phi.is_none() ? 0.0 : phi.cast<double>();
             if ((!sigma.is_none() && !(p.sigma > 0)) || (!phi.is_none() && !(p.phi > 0)))
               throw InputError(fmt::format("Coordination: sigma and phi must be > 0 (or None), got {} and {}",
                                            py::str(sigma).cast<std::string>(), py::str(phi).cast<std::string>()));
             p.count_self = count_self;
             p.method = method_argument(method, "Coordination method");
             p.threads = threads;
             p.slab = range_argument(slab, "Coordination slab (z0, z1)");
             p.check = check;
             return analysis::Coordination(p);
           }),
           py::arg("W") = std::vector<double>{8, 16, 32}, py::arg("sigma") = py::none(), py::arg("count_self") = false,
           py::arg("method") = "fast", py::arg("threads") = 0, py::arg("phi") = py::none(), py::arg("slab") = py::none(),
           py::arg("check") = 256)
      .def("compute", [](const analysis::Coordination& co, const py::object& first, const py::object& positions,
                         const py::object& radii) {
             const auto snap = snapshot_argument(first, positions, radii);
             std::shared_ptr<analysis::CoordinationResult> r;
             {
               py::gil_scoped_release release;
               const ThreadScope scope(co.params().threads);
               r = std::make_shared<analysis::CoordinationResult>(co.compute(*snap, "the snapshot"));
             }
             return r;
           },
           py::arg("snapshot"), py::arg("positions") = py::none(), py::arg("radii") = py::none(),
           "compute(snapshot) or compute(box, positions, radii=None)");

  // ---- g(r) ----
  py::class_<analysis::RdfResult, std::shared_ptr<analysis::RdfResult>>(m, "RDFResult", "g(r) at the bin centres r.")
      .def_property_readonly("r", [](const py::object& self) {
        const auto& r = self.cast<const analysis::RdfResult&>();
        return view(r.r.data(), {static_cast<py::ssize_t>(r.r.size())}, self);
      })
      .def_property_readonly("g", [](const py::object& self) {
        const auto& r = self.cast<const analysis::RdfResult&>();
        return view(r.g.data(), {static_cast<py::ssize_t>(r.g.size())}, self);
      })
      .def_property_readonly("pair_count", [](const py::object& self) {
        const auto& r = self.cast<const analysis::RdfResult&>();
        return view(r.histogram.pairs.data(), {static_cast<py::ssize_t>(r.histogram.pairs.size())}, self);
      }, "unordered pairs per bin")
      .def_property_readonly("dr", [](const analysis::RdfResult& r) { return r.dr; })
      .def_property_readonly("rmax", [](const analysis::RdfResult& r) { return r.r_max; })
      .def_property_readonly("gate", [](const analysis::RdfResult& r) { return r.gate; });

  py::class_<analysis::RDF>(m, "RDF",
                            "g(r) of a periodic packing: the pair-distance histogram (minimum image) over its ideal-gas "
                            "expectation, bins of dr up to rmax (below half the smallest perpendicular width).")
      .def(py::init([](const py::object& rmax, const py::object& dr, const std::string& method, int threads,
                       std::size_t check) {
             analysis::RdfParams p;
             p.r_max = rmax.is_none() ? 0.0 : rmax.cast<double>();
             p.dr = dr.is_none() ? 0.0 : dr.cast<double>();
             if ((!rmax.is_none() && !(p.r_max > 0)) || (!dr.is_none() && !(p.dr > 0)))
               throw InputError(fmt::format("RDF: rmax and dr must be > 0 (or None: the CLI's defaults), got {} and {}",
                                            py::str(rmax).cast<std::string>(), py::str(dr).cast<std::string>()));
             p.method = method_argument(method, "RDF method");
             p.threads = threads;
             p.check = check;
             return analysis::RDF(p);
           }),
           py::arg("rmax") = 10.0, py::arg("dr") = 0.02, py::arg("method") = "fast", py::arg("threads") = 0,
           py::arg("check") = 4000)
      .def("compute", [](const analysis::RDF& rdf, const py::object& first, const py::object& positions) {
             const auto snap = snapshot_argument(first, positions, py::none());
             std::shared_ptr<analysis::RdfResult> r;
             {
               py::gil_scoped_release release;
               const ThreadScope scope(rdf.params().threads);
               r = std::make_shared<analysis::RdfResult>(rdf.compute(*snap, "the snapshot"));
             }
             return r;
           },
           py::arg("snapshot"), py::arg("positions") = py::none(), "compute(snapshot) or compute(box, positions)");

  // ---- low-q fit and prepeak (core/sq_fit.hpp): the dicts are the JSON of `jampack fit` / `prepeak` ----
  m.def("fit_low_q", [](const py::object& q, const py::object& S, const py::object& S_sem, const py::object& q_range,
                        const py::object& n_vectors) {
          const auto range = required_range(q_range, "fit_low_q q_range");
          if (!(range.first >= 0 && range.first < range.second))
            throw InputError(fmt::format("fit_low_q: q_range ({}, {}): expected 0 <= q_min < q_max", range.first, range.second));
          const std::vector<SqBin> bins = bins_argument(q, S, S_sem, n_vectors);
          const LinearFit f = fit_linear(bins, range.first, range.second, "fit_low_q");
          return json_loads(fit_json(f, python_provenance("jampack.fit_low_q (Python)")));
        },
        py::arg("q"), py::arg("S"), py::arg("S_sem"), py::arg("q_range") = py::make_tuple(1.0, 4.0),
        py::arg("n_vectors") = py::none(),
        "Weighted least squares S = A + B q over the bins with q_min <= q <= q_max (weights 1 / S_sem^2; bins with "
        "S_sem 0 left out): the keys of `jampack fit`'s JSON (A, A_err, B, B_err, cov_AB, chi2_dof, ...).");
  m.def("prepeak", [](const py::object& q, const py::object& S, const py::object& S_sem, const py::object& q_range,
                      const py::object& baseline, const py::object& n_vectors) {
          const auto range = required_range(q_range, "prepeak q_range");
          if (!(range.first >= 0 && range.first < range.second))
            throw InputError(fmt::format("prepeak: q_range ({}, {}): expected 0 <= q_min < q_max", range.first, range.second));
          const std::vector<SqBin> bins = bins_argument(q, S, S_sem, n_vectors);
          Baseline base;
          if (baseline.is_none()) {  // the line A + B q through the same S(q) just above the range
            const double q1 = range.second, q2 = 3 * range.second;
            base.is_fit = true;
            base.fit = fit_linear(bins, q1, q2, "prepeak (baseline None: the fit A + B q over [q_max, 3 q_max])");
            base.description = fmt::format("fit A + B q of the S(q) itself over q = [{}, {}]", q1, q2);
          } else if (py::isinstance<py::dict>(baseline)) {
            const py::dict d = baseline.cast<py::dict>();
            for (const char* key : {"A", "A_err", "B", "B_err", "cov_AB"})
              if (!d.contains(key)) throw InputError(fmt::format("prepeak: the baseline dict has no '{}' (expected fit_low_q's)", key));
            base.is_fit = true;
            base.fit.A = d["A"].cast<double>();
            base.fit.A_err = d["A_err"].cast<double>();
            base.fit.B = d["B"].cast<double>();
            base.fit.B_err = d["B_err"].cast<double>();
            base.fit.cov_AB = d["cov_AB"].cast<double>();
            base.description = "fit A + B q (fit_low_q)";
          } else {
            const py::tuple t = baseline.cast<py::tuple>();
            if (t.size() != 3) throw InputError("prepeak: a reference baseline is a (q, S, S_sem) tuple");
            base.is_fit = false;
            base.reference = bins_argument(t[0], t[1], t[2], py::none());
            base.description = "S(q) given, interpolated linearly";
          }
          const Prepeak p = find_prepeak(bins, base, range.first, range.second, "prepeak");
          return json_loads(prepeak_json(p, base, python_provenance("jampack.prepeak (Python)")));
        },
        py::arg("q"), py::arg("S"), py::arg("S_sem"), py::arg("q_range") = py::make_tuple(0.0, 1.5),
        py::arg("baseline") = py::none(), py::arg("n_vectors") = py::none(),
        "The prepeak over a baseline (fit_low_q's dict, a reference (q, S, S_sem), or None: the line A + B q "
        "through the same S(q) over [q_max, 3 q_max] of q_range): the keys of `jampack prepeak`'s "
        "JSON (q_peak, height, fwhm, excess, each with _err, ...).");
}

}  // namespace jampack::python
