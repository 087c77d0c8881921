// The jampack command line: outputs with the documented headers and values, and clear failures.
#define BOOST_TEST_MODULE cli
#include <sys/wait.h>

#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "compare/contacts_compare.hpp"
#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

namespace fs = std::filesystem;

namespace {

using jampack::testing::TempDir;
using jampack::testing::Table;
using jampack::testing::read_csv;
using Result = jampack::testing::CommandResult;
Result run(const std::string& args) { return jampack::testing::run_jampack(args); }

const std::string packing = std::string(JAMPACK_SOURCE_DIR) + "/tests/data/jam_N1000_mus0.3.data";

}  // namespace

BOOST_AUTO_TEST_SUITE(cli)

BOOST_AUTO_TEST_CASE(help_describes_what_is_computed_and_units) {
  const Result r = run("sq --help");
  BOOST_TEST(r.status == 0);
  BOOST_TEST(r.output.find("inverse input length") != std::string::npos);
  BOOST_TEST(r.output.find("--tol") != std::string::npos);
  BOOST_TEST(r.output.find("q_mean,S_mean,S_sem,n_vectors") != std::string::npos);
  const Result top = run("--help");
  BOOST_TEST(top.status == 0);
  BOOST_TEST(top.output.find("structure") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(sq_of_a_jammed_packing_has_documented_columns_and_physical_values) {
  TempDir tmp;
  const Result r = run("sq " + packing + " --qmax 9 -o " + (tmp / "sq.csv") + " --per-vector " +
                       (tmp / "pv.csv"));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_REQUIRE(r.status == 0);
  const Table bins = read_csv(tmp / "sq.csv");
  BOOST_TEST(bins.header == "q_mean,S_mean,S_sem,n_vectors");
  BOOST_TEST(bins.comments.size() >= 3u);
  const Table pv = read_csv(tmp / "pv.csv");
  BOOST_TEST(pv.header == "h,k,l,qx,qy,qz,q,S");
  long n_vectors = 0;
  for (const auto& b : bins.rows) n_vectors += static_cast<long>(b[3]);
  BOOST_TEST(n_vectors == static_cast<long>(pv.rows.size()));
  // Each vector appears with its negative and the same S.
  for (std::size_t i = 0; i + 1 < pv.rows.size(); i += 2) {
    BOOST_TEST(pv.rows[i][0] == -pv.rows[i + 1][0]);
    BOOST_TEST(pv.rows[i][7] == pv.rows[i + 1][7]);
  }
  // A jammed packing of unit spheres (phi = 0.58): primary peak S ~ 2-4 near q sigma ~ 7,
  // strongly suppressed S at the lowest q.
  double peak = 0, peak_q = 0;
  for (const auto& b : bins.rows)
    if (b[1] > peak) {
      peak = b[1];
      peak_q = b[0];
    }
  BOOST_TEST(peak > 2.0);
  BOOST_TEST(peak < 4.0);
  BOOST_TEST(peak_q > 6.3);
  BOOST_TEST(peak_q < 8.2);  // bins are 2 pi / L = 0.65 wide at L = 9.65
  BOOST_TEST(bins.rows.front()[1] < 0.2);
}

BOOST_AUTO_TEST_CASE(fast_and_reference_methods_agree_through_the_command_line) {
  TempDir tmp;
  BOOST_REQUIRE(run("sq " + packing + " --qmax 5 --tol 1e-8 -o " + (tmp / "f.csv") +
                    " --per-vector " + (tmp / "fv.csv"))
                    .status == 0);
  BOOST_REQUIRE(run("sq " + packing + " --qmax 5 --method reference -o " + (tmp / "r.csv") +
                    " --per-vector " + (tmp / "rv.csv"))
                    .status == 0);
  const Table f = read_csv(tmp / "fv.csv"), r = read_csv(tmp / "rv.csv");
  BOOST_REQUIRE(f.rows.size() == r.rows.size());
  double worst = 0;
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    for (int c = 0; c < 7; ++c) BOOST_TEST(f.rows[i][c] == r.rows[i][c]);
    worst = std::max(worst, std::abs(f.rows[i][7] - r.rows[i][7]));
  }
  BOOST_TEST(worst <= 1e-8);
}

BOOST_AUTO_TEST_CASE(two_d_slab_uses_in_plane_vectors_only) {
  TempDir tmp;
  const Result r = run("sq " + packing + " --2d --slab 15:22 --qmax 6 -o " + (tmp / "s2.csv") +
                       " --per-vector " + (tmp / "v2.csv"));
  BOOST_REQUIRE(r.status == 0);
  const Table pv = read_csv(tmp / "v2.csv");
  BOOST_REQUIRE(!pv.rows.empty());
  for (const auto& row : pv.rows) {
    BOOST_TEST(row[2] == 0.0);  // l
    BOOST_TEST(row[5] == 0.0);  // q_z
  }
  bool slab_noted = false;
  for (const auto& c : read_csv(tmp / "s2.csv").comments)
    slab_noted |= c.find("slab 15:22") != std::string::npos;
  BOOST_TEST(slab_noted);
}

BOOST_AUTO_TEST_CASE(bad_requests_fail_with_one_clear_line_and_keep_existing_output) {
  TempDir tmp;
  const std::string out = tmp / "keep.csv";
  { std::ofstream(out) << "precious\n"; }
  // A malformed input file: the error names the file and the line.
  { std::ofstream(tmp / "bad.data") << "LAMMPS data\n\n10 atoms\n1 atom types\n0 1 xlo xhi\n"; }
  Result r = run("sq " + (tmp / "bad.data") + " -o " + out);
  BOOST_TEST(r.status == 2);
  BOOST_TEST(r.output.find("bad.data") != std::string::npos);
  // Command-line mistakes are usage errors (64), refused before anything is read.
  r = run("sq " + packing + " --slab 0:5 -o " + out);
  BOOST_TEST(r.status == 64);
  BOOST_TEST(r.output.find("--2d") != std::string::npos);
  r = run("sq " + packing + " --tol -1 -o " + out);
  BOOST_TEST(r.status == 64);
  r = run("sq " + packing + " --2d --slab 5 -o " + out);
  BOOST_TEST(r.status == 64);
  BOOST_TEST(r.output.find("Z0:Z1") != std::string::npos);
  r = run("sq " + packing + " --qmax 60 --max-memory 0.001 -o " + out);
  BOOST_TEST(r.status == 4);
  BOOST_TEST(r.output.find("--fold") != std::string::npos);
  r = run("sq " + packing + " --upsampling 1.25 --tol 1e-13 -o " + out);
  BOOST_TEST(r.status == 3);
  r = run("sq " + packing + " --upsampling 1 -o " + out);
  BOOST_TEST(r.status == 64);
  BOOST_TEST(r.output.find("expected auto or a number > 1") != std::string::npos);
  r = run("sq " + packing + " --upsampling two -o " + out);
  BOOST_TEST(r.status == 64);
  std::ifstream f(out);
  std::string content;
  std::getline(f, content);
  BOOST_TEST(content == "precious");
}

BOOST_AUTO_TEST_CASE(compare_gate_passes_on_the_standard_cases) {
  const Result r = run("compare sq --tol 1e-6");
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == 0);
  BOOST_TEST(r.output.find("FAIL") == std::string::npos);
  BOOST_TEST(r.output.find("PASS") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(forces_of_a_lammps_jammed_packing_give_its_pressure_and_balance) {
  TempDir tmp;
  const std::string case_file = std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_mus0.3.toml";
  const Result r = run("forces " + packing + " --case " + case_file + " -o " + (tmp / "f.csv"));
  BOOST_TEST_MESSAGE(r.output);
  BOOST_REQUIRE(r.status == 0);
  const Table t = read_csv(tmp / "f.csv");
  BOOST_TEST(t.header == "id,fx,fy,fz,tx,ty,tz");
  BOOST_REQUIRE(t.rows.size() == 1000u);
  double sum[3] = {0, 0, 0}, largest = 0;
  for (const auto& row : t.rows)
    for (int c = 0; c < 3; ++c) {
      sum[c] += row[1 + c];
      largest = std::max(largest, std::abs(row[1 + c]));
    }
  for (double v : sum) BOOST_TEST(std::abs(v) < 1e-12 * largest * 1000);
  // The packing was jammed by LAMMPS at P sigma/k = 1e-5 until |sigma - P I| / P < 1e-3: the
  // virial of its normal forces (tangential forces carry no trace) gives that pressure back.
  double P = 0;
  for (const auto& c : t.comments) {
    const auto at = c.find("; P = ");
    if (at != std::string::npos) P = std::stod(c.substr(at + 6));
  }
  BOOST_TEST(std::abs(P - 1e-5) < 1e-3 * 1e-5);
  // Bad requests.
  // The fast kernel gives the same forces (rounding level: different summation order).
  BOOST_REQUIRE(run("forces " + packing + " --case " + case_file + " --kernel fast -o " + (tmp / "g.csv")).status == 0);
  const Table g = read_csv(tmp / "g.csv");
  BOOST_REQUIRE(g.rows.size() == t.rows.size());
  double worst = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    for (int c = 0; c < 7; ++c) worst = std::max(worst, std::abs(g.rows[i][c] - t.rows[i][c]));
  // Absolute, in units of k_n sigma (both 1 here): an overlap of ~1e-5 sigma is the difference of
  // coordinates of ~20 sigma, so each kernel's forces carry a rounding error ~1e-15 k_n sigma
  // whatever the summation order; a relative criterion on 1e-5 forces would be meaningless.
  BOOST_TEST(worst <= 1e-12);
  BOOST_TEST(run("forces " + packing + " --case " + case_file + " --kernel quick -o " + (tmp / "g.csv")).status == 64);
  // --stress: contact numbers and per-particle virials that add up to the global ones.
  BOOST_REQUIRE(run("forces " + packing + " --case " + case_file + " --kernel fast --stress -o " + (tmp / "s.csv")).status == 0);
  const Table st = read_csv(tmp / "s.csv");
  BOOST_TEST(st.header == "id,fx,fy,fz,tx,ty,tz,z,wxx,wxy,wxz,wyx,wyy,wyz,wzx,wzy,wzz");
  double W[9] = {}, z_sum = 0;
  for (const auto& row : st.rows) {
    z_sum += row[7];
    for (int k = 0; k < 9; ++k) W[k] += row[8 + k];
  }
  double W_total[9] = {}, contacts = 0;
  for (const auto& c : st.comments) {
    if (auto at = c.find("W_ab = sum r_a F_b): "); at != std::string::npos) {
      std::string rest = c.substr(at + 21);
      for (char& ch : rest)
        if (ch == '/') ch = ' ';
      std::istringstream in(rest);
      for (double& w : W_total) in >> w;
    }
    if (auto at = c.find("; contacts: "); at != std::string::npos) contacts = std::stod(c.substr(at + 12));
  }
  BOOST_TEST(contacts > 1000);
  BOOST_TEST(z_sum == 2 * contacts);
  for (int k = 0; k < 9; ++k) BOOST_TEST(std::abs(W[k] - W_total[k]) <= 1e-12 * std::abs(W_total[0]));
  { std::ofstream(tmp / "bad.toml") << "[interaction]\nkn = 1\nmu = 0.3\n[run]\ndt = 0.03\n"; }
  const Result bad = run("forces " + packing + " --case " + (tmp / "bad.toml") + " -o " + (tmp / "g.csv"));
  BOOST_TEST(bad.status == 2);
  BOOST_TEST(bad.output.find("[interaction] mu is not a known key") != std::string::npos);
}

// Reads one dataset of an H5MD file through h5py into text, one number per line.
std::vector<double> h5_values(const std::string& file, const std::string& dataset) {
  const std::string out = file + ".values.txt";
  const std::string cmd = std::string(JAMPACK_PYTHON) +
                          " -c \"import h5py, numpy; numpy.savetxt('" + out + "', numpy.ravel(h5py.File('" +
                          file + "')['" + dataset + "'][()]), fmt='%.17g')\"";
  BOOST_REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream f(out);
  std::vector<double> v;
  double x;
  while (f >> x) v.push_back(x);
  return v;
}

BOOST_AUTO_TEST_CASE(nve_continued_from_its_own_output_equals_the_uninterrupted_run) {
  TempDir tmp;
  const std::string case_file = std::string(JAMPACK_SOURCE_DIR) + "/cases/jam_all0.3.toml";
  const std::string base = "nve " + packing + " --case " + case_file;
  const Result whole = run(base + " --steps 60 --threads 2 -o " + (tmp / "whole.h5"));
  BOOST_TEST_MESSAGE(whole.output);
  BOOST_REQUIRE(whole.status == 0);
  BOOST_TEST(whole.output.find("particle-steps/s") != std::string::npos);
  BOOST_TEST(whole.output.find("contact-kernel check") != std::string::npos);
  BOOST_REQUIRE(run(base + " --steps 25 --no-check --threads 1 -o " + (tmp / "half.h5")).status == 0);
  BOOST_REQUIRE(run("nve " + (tmp / "half.h5") + " --case " + case_file +
                    " --steps 35 --no-check --threads 2 -o " + (tmp / "rest.h5")).status == 0);
  for (const char* d : {"particles/all/position/value", "particles/all/velocity/value",
                        "particles/all/omega/value", "particles/all/force/value",
                        "jampack/contact_history/pairs", "jampack/contact_history/tangential",
                        "jampack/contact_history/rolling", "jampack/contact_history/twisting",
                        "jampack/neighbour_list/reference_position"}) {
    BOOST_TEST_INFO(d);
    const auto a = h5_values(tmp / "whole.h5", d), b = h5_values(tmp / "rest.h5", d);
    BOOST_TEST(a.size() > 0u);
    BOOST_TEST(a == b);  // bit for bit (%.17g)
  }
  // The reference kernel runs the same physics: positions agree to rounding after 60 steps.
  BOOST_REQUIRE(run(base + " --steps 60 --kernel reference -o " + (tmp / "ref.h5")).status == 0);
  // (The fast run keeps its particles in cell order, the reference in id order; both write
  // their files in id order. Matched by id all the same.)
  const auto xf = h5_values(tmp / "whole.h5", "particles/all/position/value");
  const auto xr = h5_values(tmp / "ref.h5", "particles/all/position/value");
  const auto idf = h5_values(tmp / "whole.h5", "particles/all/id/value");
  const auto idr = h5_values(tmp / "ref.h5", "particles/all/id/value");
  BOOST_REQUIRE(xf.size() == xr.size());
  BOOST_REQUIRE(idf.size() == idr.size());
  BOOST_TEST(idf == idr);
  BOOST_TEST(std::is_sorted(idf.begin(), idf.end()));
  std::map<double, std::size_t> row_of;
  for (std::size_t i = 0; i < idr.size(); ++i) row_of[idr[i]] = i;
  double worst = 0;
  for (std::size_t i = 0; i < idf.size(); ++i)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(xf[3 * i + c] - xr[3 * row_of.at(idf[i]) + c]));
  BOOST_TEST(worst < 1e-12);
  // Springs would be lost in a LAMMPS data file: refused before the run, naming the file.
  const Result lossy = run(base + " --steps 2 --no-check -o " + (tmp / "out.data"));
  BOOST_TEST(lossy.status == 64);
  BOOST_TEST(lossy.output.find("only H5MD") != std::string::npos);
  BOOST_TEST(!std::filesystem::exists(tmp / "out.data"));
}

BOOST_AUTO_TEST_CASE(nve_refuses_an_unstable_dt_and_stops_a_blow_up) {
  TempDir tmp;
  // dt beyond 2/omega of the normal mode (omega^2 = 2 k_n / m = 2): refused before any step.
  { std::ofstream(tmp / "fast.toml") << "[interaction]\nkn = 1.0\ngamma_n = 0.5\n[particles]\ndiameter = 1.0\n"
                                         "density = 1.909859317102744\n[run]\ndt = 1.5\n"; }
  const Result unstable = run("nve " + packing + " --case " + (tmp / "fast.toml") + " --steps 10 -o " + (tmp / "x.h5"));
  BOOST_TEST(unstable.status == 2);
  BOOST_TEST(unstable.output.find("stability limit") != std::string::npos);
  BOOST_TEST(!std::filesystem::exists(tmp / "x.h5"));
  // A legal dt but spheres thrown together at speed 3: overlaps beyond half a radius stop the run.
  { std::ofstream(tmp / "soft.toml") << "[interaction]\nkn = 1.0\ndamping = \"velocity\"\ngamma_n = 0.0\n[particles]\n"
                                         "diameter = 1.0\ndensity = 1.909859317102744\n[run]\ndt = 0.05\n"; }
  {
    std::ofstream f(tmp / "pair.data");
    f << "two spheres\n\n2 atoms\n1 atom types\n\n0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n\n"
         "Atoms # sphere\n\n1 1 1.0 1.909859317102744 4.0 5 5\n2 1 1.0 1.909859317102744 6.0 5 5\n\n"
         "Velocities\n\n1 1.5 0 0 0 0 0\n2 -1.5 0 0 0 0 0\n";
  }
  const Result blow = run("nve " + (tmp / "pair.data") + " --case " + (tmp / "soft.toml") +
                          " --steps 400 --kernel reference -o " + (tmp / "y.h5"));
  BOOST_TEST_MESSAGE(blow.output);
  BOOST_TEST(blow.status == 3);
  BOOST_TEST(blow.output.find("blow-up at step") != std::string::npos);
  BOOST_TEST(!std::filesystem::exists(tmp / "y.h5"));
}

// A bed between a floor and a ceiling under gravity: nve continues bit for bit across a restart
// (wall springs included), forces account for walls and gravity, and a sphere outside the walls
// is refused naming the input.
BOOST_AUTO_TEST_CASE(nve_between_walls_under_gravity_restarts_bit_for_bit) {
  TempDir tmp;
  jampack::compare::DenseConfigSpec spec = jampack::compare::wall_config();
  spec.n = 300;
  const jampack::Snapshot bed = jampack::compare::dense_random_spheres(spec);
  jampack::io::write_snapshot(tmp / "bed.data", jampack::io::Format::lammps_data, bed, jampack::Provenance{});
  {
    std::ofstream c(tmp / "bed.toml");
    c.precision(17);
    c << "[interaction]\nkn = 1.0\ngamma_n = 0.5\ntangential = \"linear_history\"\nkt = 0.2857142857142857\n"
         "xgamma_t = 0.5\nmu_s = 0.3\nrolling = \"sds\"\nk_roll = 0.2857142857142857\ngamma_roll = 0.125\n"
         "mu_roll = 0.3\n[particles]\ndensity = 1.909859317102744\n[run]\ndt = 0.02\n[walls]\nzlo = "
      << bed.box.zlo() << "\nzhi = " << bed.box.zhi() << "\n[gravity]\nacceleration = [0.0, 0.0, -0.05]\n";
  }
  const std::string base = "nve " + (tmp / "bed.data") + " --case " + (tmp / "bed.toml") + " --max-overlap 0.9";
  const Result whole = run(base + " --steps 40 --threads 2 -o " + (tmp / "whole.h5"));
  BOOST_TEST_MESSAGE(whole.output);
  BOOST_REQUIRE(whole.status == 0);
  BOOST_TEST(whole.output.find("wall contacts") != std::string::npos);
  BOOST_TEST(whole.output.find("contact-kernel check") != std::string::npos);
  BOOST_REQUIRE(run(base + " --steps 15 --no-check --threads 1 -o " + (tmp / "half.h5")).status == 0);
  BOOST_REQUIRE(run("nve " + (tmp / "half.h5") + " --case " + (tmp / "bed.toml") + " --max-overlap 0.9" +
                    " --steps 25 --no-check --threads 2 -o " + (tmp / "rest.h5")).status == 0);
  for (const char* d : {"particles/all/position/value", "particles/all/velocity/value",
                        "particles/all/omega/value", "particles/all/force/value",
                        "particles/all/torque/value", "jampack/contact_history/pairs",
                        "jampack/contact_history/rolling", "jampack/wall_history/particle",
                        "jampack/wall_history/tangential", "jampack/wall_history/rolling"}) {
    BOOST_TEST_INFO(d);
    const auto a = h5_values(tmp / "whole.h5", d), b = h5_values(tmp / "rest.h5", d);
    BOOST_TEST(a.size() > 0u);
    BOOST_TEST(a == b);
  }
  // Pair forces cancel in the sum over particles: sum F = (wall force) + M g, component by
  // component; the walls' share is reported in the # lines.
  const Result f = run("forces " + (tmp / "bed.data") + " --case " + (tmp / "bed.toml") + " --kernel fast -o " +
                       (tmp / "f.csv"));
  BOOST_REQUIRE(f.status == 0);
  const Table t = read_csv(tmp / "f.csv");
  double wall[3] = {0, 0, 0}, sum[3] = {0, 0, 0}, largest = 0;
  for (const auto& c : t.comments)
    if (auto at = c.find("total wall force "); at != std::string::npos) {
      std::istringstream in(c.substr(at + 17));
      in >> wall[0] >> wall[1] >> wall[2];
    }
  BOOST_TEST(wall[2] != 0.0);
  double per_area = 0;
  for (const auto& c : t.comments)
    if (auto at = c.find("z wall force per x-y cross-section lx ly = "); at != std::string::npos)
      per_area = std::stod(c.substr(at + 43));
  BOOST_TEST(per_area == wall[2] / (bed.box.lx() * bed.box.ly()), boost::test_tools::tolerance(1e-12));
  for (const auto& row : t.rows)
    for (int c = 0; c < 3; ++c) {
      sum[c] += row[1 + c];
      largest = std::max(largest, std::abs(row[1 + c]));
    }
  double M = 0;
  const auto mass = jampack::sphere_masses(bed.particles, spec.density);
  for (double m : mass) M += m;
  BOOST_TEST(std::abs(sum[0] - wall[0]) < 1e-12 * largest * t.rows.size());
  BOOST_TEST(std::abs(sum[1] - wall[1]) < 1e-12 * largest * t.rows.size());
  BOOST_TEST(std::abs(sum[2] - (wall[2] - 0.05 * M)) < 1e-12 * largest * t.rows.size());
  // A floor above some centres: refused, naming the input and the walls.
  {
    std::ofstream c(tmp / "high.toml");
    c << "[interaction]\nkn = 1.0\n[run]\ndt = 0.02\n[walls]\nzlo = 2.0\n";
  }
  const Result high = run("forces " + (tmp / "bed.data") + " --case " + (tmp / "high.toml") + " -o " + (tmp / "h.csv"));
  BOOST_TEST(high.status == 2);
  BOOST_TEST(high.output.find("is not between the walls") != std::string::npos);
  BOOST_TEST(high.output.find("bed.data") != std::string::npos);
  BOOST_TEST(!fs::exists(tmp / "h.csv"));
}

BOOST_AUTO_TEST_CASE(compare_contacts_checks_a_scene) {
  const Result r = run("compare contacts --case " + std::string(JAMPACK_SOURCE_DIR) +
                       "/cases/jam_mus0.3.toml --steps 300");
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == 0);
  BOOST_TEST(r.output.find("agrees with the reference on this scene (tolerances: force 1e-12, trajectory 1e-09)") !=
             std::string::npos);
  // A tolerance no two kernels summing in different orders meet: the check fails, exit 5.
  const Result strict = run("compare contacts --case " + std::string(JAMPACK_SOURCE_DIR) +
                            "/cases/jam_mus0.3.toml --steps 300 --check-trajectory-tolerance 0");
  BOOST_TEST(strict.status == 5, strict.output);
  BOOST_TEST(strict.output.find(" > 0 after 300 steps") != std::string::npos, strict.output);
}

BOOST_AUTO_TEST_SUITE_END()
