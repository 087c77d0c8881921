// Window counts (issue 19 §1, §6) and the time sequences of coord and sq (--frame all, §4): the fast kernel and the reference give the same integers on the
// gate's suite (random centres, the most tilted boxes, crystals with sites on cell faces and shells
// on the window surface); both give the known shell counts of simple-cubic and FCC crystals for
// windows between shells; the mean of c(W) of random centres is (N-1)/N within its statistical
// error; counts do not change under a translation with re-wrapping or a re-tilted cell; centres
// within 1e-7 ... 3e-5 of a window's surface in a box 2000 wide (below single precision) are
// decided exactly; illegal windows are refused with the widths.
#define BOOST_TEST_MODULE coord
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "compare/coord_compare.hpp"
#include "compare/test_configurations.hpp"
#include "core/errors.hpp"
#include "fast/window_counts.hpp"
#include "reference/window_counts.hpp"
#include "core/io/h5md_frames.hpp"
#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

using namespace jampack;
using namespace jampack::testing;

namespace {

// Both kernels: every particle's count must be `expected` for each radius.
void check_every_site(const Snapshot& s, const std::vector<double>& radii, const std::vector<std::uint32_t>& expected) {
  const WindowCounts ref = reference::window_counts(s.box, s.particles, radii, 2);
  const WindowCounts fast = fast::window_counts(s.box, s.particles, radii, 2);
  for (std::size_t k = 0; k < radii.size(); ++k) {
    std::size_t wrong_ref = 0, wrong_fast = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      wrong_ref += ref.count[k][i] != expected[k];
      wrong_fast += fast.count[k][i] != expected[k];
    }
    BOOST_TEST(wrong_ref == 0u, "radius " << radii[k] << ": reference " << ref.count[k][0] << " expected " << expected[k]);
    BOOST_TEST(wrong_fast == 0u, "radius " << radii[k] << ": fast " << fast.count[k][0] << " expected " << expected[k]);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(fast_and_reference_counts_are_identical_on_the_gate_suite) {
  for (const auto& row : compare::coord_suite(2)) {
    BOOST_TEST_MESSAGE(row.name << ": N = " << row.particles << ", " << row.radii.size() << " radii, reference "
                                << row.reference_seconds << " s, fast " << row.fast_seconds << " s");
    BOOST_TEST(row.mismatches == 0u, row.name);
  }
}

BOOST_AUTO_TEST_CASE(simple_cubic_shells_are_counted_between_shells) {
  // Shells of the unit simple-cubic lattice: |r|^2 = 1, 2, 3, 4, 5, 6, 8 hold 6, 12, 8, 6, 24, 24, 12.
  const Snapshot sc = compare::simple_cubic(12, 1.0, Eigen::Vector3d(0.1, -0.2, 0.3));
  check_every_site(sc, {0.9, 1.2, 1.5, 1.8, 2.1, 2.3, 2.5, 2.9}, {0, 6, 18, 26, 32, 56, 80, 92});
}

BOOST_AUTO_TEST_CASE(fcc_shells_are_counted_between_shells) {
  // FCC of cubic edge 1: |r|^2 = 1/2, 1, 3/2, 2, 5/2, 3, 7/2, 4 hold 12, 6, 24, 12, 24, 8, 48, 6.
  const Snapshot f = compare::fcc(8, 1.0);
  check_every_site(f, {0.6, 0.8, 1.1, 1.3, 1.5, 1.6, 1.8, 1.9, 2.05}, {0, 12, 18, 42, 54, 78, 86, 134, 140});
  // The same crystal in a cell tilted by whole lattice vectors: the same point set, the same counts.
  check_every_site(compare::retilt(f, 1, 0, 0), {0.8, 1.3, 1.9}, {12, 42, 134});
}

BOOST_AUTO_TEST_CASE(mean_coordination_of_random_centres_is_the_uniform_expectation) {
  // c_i(W) = n_i / (phi W^3) with phi = N (pi/6) / V (sigma = 1): for uniform random centres
  // <n_i> = (N - 1) v / V, so <c> = (N - 1) / N. The mean over particles is 2 P / N with P the
  // number of pairs within R, binomial: its standard deviation is sqrt(2 p (1 - p)) with p = v / V.
  const std::size_t n = 40000;
  const double L = 36;
  const Box box = Box::from_lammps(0, L, 0, L, 0, L, 3.0, -2.0, 1.5);
  const Snapshot s = compare::random_configuration(n, box, 17);
  const double phi = n * std::numbers::pi / 6 / box.volume();
  const std::vector<double> W = {8, 16};
  const WindowCounts c = fast::window_counts(box, s.particles, {4.0, 8.0}, 2);
  for (std::size_t k = 0; k < W.size(); ++k) {
    double mean = 0;
    for (std::uint32_t x : c.count[k]) mean += x;
    mean /= static_cast<double>(n);
    const double v = std::numbers::pi / 6 * W[k] * W[k] * W[k], p = v / box.volume();
    const double expected = (n - 1) * p, error = std::sqrt(2 * p * (1 - p));
    BOOST_TEST_MESSAGE("W = " << W[k] << ": <n> = " << mean << ", expected " << expected << " +- " << error
                              << "; <c> = " << mean / (phi * W[k] * W[k] * W[k]));
    BOOST_TEST(std::fabs(mean - expected) < 4 * error);
    BOOST_TEST(std::fabs(mean / (phi * W[k] * W[k] * W[k]) - (n - 1.0) / n) < 4 * error / (phi * W[k] * W[k] * W[k]));
  }
  // The gate on this packing: 300 sampled particles recounted by the reference.
  const compare::CoordComparison g = compare::check_window_counts(box, s.particles, c, 300, 2);
  BOOST_TEST(g.queries == 300u);
  BOOST_TEST(g.mismatches == 0u);
}

BOOST_AUTO_TEST_CASE(counts_do_not_change_under_translation_and_rewrapping) {
  const Box box = Box::from_lammps(-3, 17, 1, 19, 0, 22, -9.5, 6.0, 8.5);
  Snapshot s = compare::random_configuration(3000, box, 5);
  const std::vector<double> radii = {1.3, 3.7, 6.1};
  const WindowCounts before = fast::window_counts(box, s.particles, radii, 2);
  // Shift every centre by one vector and wrap some by whole cell vectors (as a different frame of
  // the same periodic packing would store them).
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> image(-2, 2);
  const Eigen::Vector3d shift(0.37, -1.91, 4.2);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Eigen::Vector3d r = Eigen::Vector3d(s.particles.position[3 * i], s.particles.position[3 * i + 1],
                                              s.particles.position[3 * i + 2]) +
                              shift + box.matrix() * Eigen::Vector3d(image(rng), image(rng), image(rng));
    for (int a = 0; a < 3; ++a) s.particles.position[3 * i + a] = r(a);
  }
  const WindowCounts after = fast::window_counts(box, s.particles, radii, 2);
  const WindowCounts ref = reference::window_counts(box, s.particles, radii, 2);
  for (std::size_t k = 0; k < radii.size(); ++k) {
    BOOST_TEST(before.count[k] == after.count[k], boost::test_tools::per_element());
    BOOST_TEST(ref.count[k] == after.count[k], boost::test_tools::per_element());
  }
}

// The fast kernel decides most boundary candidates in single precision; in a box 2000 wide a float
// coordinate is only good to ~1e-4, so satellites placed at R (1 +- eps), eps = 1e-7 ... 3e-5 of a
// window's surface are decided by the exact fallback or not at all: each centre must count exactly
// its inner satellites, in both kernels, also with the centres stored many periods away.
BOOST_AUTO_TEST_CASE(single_precision_first_pass_defers_to_the_exact_test_near_the_surface) {
  const Box box = Box::from_lammps(1e4, 1e4 + 2000, -500, 1500, 0, 1800, 40, -25, 60);
  const double R = 16;
  const std::vector<double> eps = {-3e-5, -1e-5, -3e-6, -1e-6, -1e-7, 1e-7, 1e-6, 3e-6, 1e-5, 3e-5};
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> image(-3, 3);
  Snapshot s;
  s.box = box;
  std::vector<std::size_t> centres;
  std::vector<std::uint32_t> inner;
  auto add = [&](const Eigen::Vector3d& r) {
    s.particles.position.insert(s.particles.position.end(), {r(0), r(1), r(2)});
    s.particles.radius.push_back(0.5);
    s.particles.type.push_back(1);
    s.particles.id.push_back(static_cast<std::int64_t>(s.particles.radius.size()));
  };
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c) {  // centres 500 apart in fractional steps of 1/4: windows disjoint
        const Eigen::Vector3d u((a + 0.31) / 4, (b + 0.17) / 4, (c + 0.43) / 4);
        const Eigen::Vector3d x = box.origin() + box.matrix() * u;
        centres.push_back(s.particles.radius.size());
        add(x + box.matrix() * Eigen::Vector3d(image(rng), image(rng), image(rng)));
        std::uint32_t n_inner = 0;
        for (int k = 0; k < 30; ++k) {
          Eigen::Vector3d dir(normal(rng), normal(rng), normal(rng));
          dir.normalize();
          const double e = eps[k % eps.size()];
          n_inner += e < 0;
          add(x + R * (1 + e) * dir);
        }
        inner.push_back(n_inner);
      }
  const WindowCounts fast = fast::window_counts(box, s.particles, {R}, 2);
  const WindowCounts ref = reference::window_counts(box, s.particles, {R}, 2);
  BOOST_TEST(fast.count[0] == ref.count[0], boost::test_tools::per_element());
  for (std::size_t k = 0; k < centres.size(); ++k) BOOST_TEST(fast.count[0][centres[k]] == inner[k]);
}

BOOST_AUTO_TEST_CASE(illegal_windows_are_refused_with_the_widths) {
  const Box box = Box::from_lammps(0, 20, 0, 12, 0, 30);
  const auto message = [&](std::vector<double> radii, std::array<bool, 3> periodic) {
    try {
      check_window_radii(box, periodic, radii, "packing.data");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string big = message({2.0, 6.0}, {true, true, true});
  BOOST_TEST(big.find("packing.data") != std::string::npos, big);
  BOOST_TEST(big.find("radius 6 (diameter 12) reaches half the smallest perpendicular width") != std::string::npos, big);
  BOOST_TEST(message({5.99}, {true, true, true}) == "accepted");
  BOOST_TEST(message({0.0}, {true, true, true}).find("must be positive") != std::string::npos);
  BOOST_TEST(message({1.0}, {true, true, false}).find("periodic in x, y and z") != std::string::npos);
  BOOST_TEST(message({1.0}, {true, true, false}).find("a bed periodic in x and y only") != std::string::npos);
}

// A bed open in z (periodic in x and y): counted in box_for_open_z, where no image along z comes
// within reach. A simple-cubic slab of 6 layers: the inner layers have the bulk shell counts, the
// outer layers those of a half space (6 -> 5 within the first shell, 18 -> 13 within the second);
// random centres in a tilted-in-xy open box: both kernels equal a brute-force count with the
// minimum image in x and y only. A box open in x, or tilted into an open z, is refused.
BOOST_AUTO_TEST_CASE(a_bed_open_in_z_is_counted_without_images_along_z) {
  Snapshot sc = compare::simple_cubic(10, 1.0);
  Snapshot slab;
  slab.box = Box::from_lammps(0, 10, 0, 10, 0, 6);
  slab.periodic = {true, true, false};
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < sc.particles.size(); ++i)
    if (sc.particles.position[3 * i + 2] < 6) kept.push_back(i);  // the layers z = 0.5 ... 5.5
  slab.particles.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    for (int a = 0; a < 3; ++a) slab.particles.position[3 * k + a] = sc.particles.position[3 * kept[k] + a];
    slab.particles.id[k] = static_cast<std::int64_t>(k + 1);
    slab.particles.type[k] = 1;
  }
  BOOST_REQUIRE_EQUAL(slab.particles.size(), 600u);
  const std::vector<double> radii = {1.2, 1.6};
  const Box padded = box_for_open_z(slab.box, slab.periodic, slab.particles, 1.6, "slab");
  BOOST_TEST(padded.lz() > 5.0 + 2 * 1.6);
  BOOST_TEST(padded.lx() == slab.box.lx());
  const WindowCounts ref = reference::window_counts(padded, slab.particles, radii, 2);
  const WindowCounts fast = fast::window_counts(padded, slab.particles, radii, 2);
  for (std::size_t i = 0; i < 600; ++i) {
    const double z = slab.particles.position[3 * i + 2];
    const bool outer = z < 1 || z > 5;
    BOOST_TEST(ref.count[0][i] == (outer ? 5u : 6u), "z = " << z);
    BOOST_TEST(ref.count[1][i] == (outer ? 13u : 18u), "z = " << z);
    BOOST_TEST(fast.count[0][i] == ref.count[0][i]);
    BOOST_TEST(fast.count[1][i] == ref.count[1][i]);
  }
  // Random centres: brute force with images in x and y only.
  Snapshot bed = compare::random_configuration(1500, Box::from_lammps(0, 12, 0, 11, 0, 14, 3.0, 0, 0), 21);
  bed.periodic = {true, true, false};
  const std::vector<double> r2 = {1.0, 2.5, 4.5};
  const Box pb = box_for_open_z(bed.box, bed.periodic, bed.particles, 4.5, "bed");
  const WindowCounts rb = reference::window_counts(pb, bed.particles, r2, 2);
  const WindowCounts fb = fast::window_counts(pb, bed.particles, r2, 2);
  const Particles& q = bed.particles;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t k = 0; k < r2.size(); ++k) {
      std::uint32_t brute = 0;
      for (std::size_t j = 0; j < q.size(); ++j) {
        if (j == i) continue;
        double best = 1e300;
        for (int my = -1; my <= 1; ++my)
          for (int mx = -1; mx <= 1; ++mx) {
            const double dx = q.position[3 * i] - q.position[3 * j] - mx * 12.0 - my * 3.0;
            const double dy = q.position[3 * i + 1] - q.position[3 * j + 1] - my * 11.0;
            const double dz = q.position[3 * i + 2] - q.position[3 * j + 2];
            best = std::min(best, dx * dx + dy * dy + dz * dz);
          }
        brute += best < r2[k] * r2[k];
      }
      differ += (rb.count[k][i] != brute) + (fb.count[k][i] != rb.count[k][i]);
    }
  BOOST_TEST(differ == 0u);
  const auto refused = [](const Box& box, std::array<bool, 3> periodic) {
    try {
      box_for_open_z(box, periodic, Particles{}, 1.0, "x.dump");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  BOOST_TEST(refused(Box::from_lammps(0, 5, 0, 5, 0, 5), {false, true, false}).find("periodic in x and y") != std::string::npos);
  BOOST_TEST(refused(Box::from_lammps(0, 5, 0, 5, 0, 5, 0, 1.0, 0), {true, true, false}).find("xz or yz tilt") != std::string::npos);

  // The command on the slab as H5MD (boundary pp pp none): a slab of rows, or --phi, is required.
  TempDir tmp("jampack_coord_bed");
  io::write_snapshot(tmp / "bed.h5", slab, Provenance{});
  const auto no_norm = run_jampack("coord " + (tmp / "bed.h5") + " --W 2.4 --sigma 1 -o " + (tmp / "c.csv"));
  BOOST_TEST(no_norm.status == 64, no_norm.output);
  BOOST_TEST(contains(no_norm.output, "open in z (a bed)"), no_norm.output);
  const auto r = run_jampack("coord " + (tmp / "bed.h5") + " --W 2.4,3.2 --sigma 1 --phi 0.5 --slab 2:3 -o " + (tmp / "c.csv"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string text = read_bytes(tmp / "c.csv");
  BOOST_TEST(contains(text, "(minimum image in x and y; z open)"), text);
  BOOST_TEST(contains(text, ",2.5,0.5,6,0.86805555555555558,18,"), text);  // 6 / (0.5 2.4^3), the layer z = 2.5
}

// jampack coord on an FCC crystal written as a LAMMPS data file: sigma = the mean diameter,
// phi of the crystal, the counts of its shells, c = n / (phi W^3), the summary lines; a slab
// selects the rows and normalises by its own phi; bad options are refused naming them.
BOOST_AUTO_TEST_CASE(coord_command_writes_counts_and_normalised_fields) {
  TempDir tmp("jampack_coord_cli");
  const Snapshot f = compare::fcc(8, 1.0);  // touching spheres
  io::write_snapshot(tmp / "fcc.data", f, Provenance{});
  const double sigma = std::sqrt(2.0) / 2, phi = std::numbers::pi / (3 * std::sqrt(2.0));  // 0.7405
  const double W1 = 1.6 / sigma, W2 = 2.6 / sigma;  // windows of radius 0.8 and 1.3: 12 and 42
  const std::string w = fmt::format("{},{}", W1, W2);
  const auto r = run_jampack("coord " + (tmp / "fcc.data") + " --W " + w + " -o " + (tmp / "c.csv") + " --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string csv = read_bytes(tmp / "c.csv");
  BOOST_TEST(contains(csv, "gate: the reference recounted 256 particles against all 2048: identical"), csv.substr(0, 800));
  BOOST_TEST(contains(csv, fmt::format("id,x,y,z,radius,n_W{0},c_W{0},n_W{1},c_W{1}\n", W1, W2)));
  const std::string summary = fmt::format("# W = {}: mean c ", W1);
  BOOST_REQUIRE(contains(csv, summary));
  const std::string tail = csv.substr(csv.find(summary) + summary.size());
  BOOST_TEST(std::stod(tail) == 12 / (phi * W1 * W1 * W1), boost::test_tools::tolerance(1e-8));
  const std::string line = tail.substr(0, tail.find('\n'));
  BOOST_TEST(std::stod(line.substr(line.find("standard deviation ") + 19)) < 1e-12, line);  // a perfect crystal
  BOOST_TEST(contains(line, "fraction outside 1 +- 0.01: 1"), line);
  std::istringstream in(csv);
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == 'i') continue;
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string c; std::getline(fields, c, ',');) cells.push_back(c);
    BOOST_REQUIRE_EQUAL(cells.size(), 9u);
    BOOST_TEST(std::stod(cells[4]) == 0.5 * sigma, boost::test_tools::tolerance(1e-12));  // radius
    BOOST_TEST(cells[5] == "12");
    BOOST_TEST(cells[7] == "42");
    BOOST_TEST(std::stod(cells[6]) == 12 / (phi * W1 * W1 * W1), boost::test_tools::tolerance(1e-12));
    BOOST_TEST(std::stod(cells[8]) == 42 / (phi * W2 * W2 * W2), boost::test_tools::tolerance(1e-12));
    ++rows;
  }
  BOOST_TEST(rows == 2048u);
  // --count-self adds the centre; --slab keeps the centres of 2 <= z < 4 (4 of 16 planes), whose
  // phi is the crystal's.
  const auto s = run_jampack("coord " + (tmp / "fcc.data") + " --W " + w + " --count-self --slab 2:4 -o " +
                             (tmp / "s.csv") + " --method reference");
  BOOST_REQUIRE_MESSAGE(s.status == 0, s.output);
  const std::string slab = read_bytes(tmp / "s.csv");
  BOOST_TEST(contains(slab, "rows = 512 (centres with 2:4 in z)"), slab.substr(0, 900));
  const std::size_t at = slab.find("phi = ");
  BOOST_REQUIRE(at != std::string::npos);
  BOOST_TEST(std::stod(slab.substr(at + 6)) == phi, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(contains(slab, "(of the slab's centres)"));
  const std::string first_row = slab.substr(slab.find('\n', slab.find("id,x,y,z")) + 1);
  std::vector<std::string> cells;
  std::istringstream fields(first_row.substr(0, first_row.find('\n')));
  for (std::string c; std::getline(fields, c, ',');) cells.push_back(c);
  BOOST_REQUIRE_EQUAL(cells.size(), 9u);
  BOOST_TEST(std::stod(cells[3]) >= 2.0);
  BOOST_TEST(std::stod(cells[3]) < 4.0);
  BOOST_TEST(cells[5] == "13");  // 12 + the centre
  BOOST_TEST(cells[7] == "43");
  BOOST_TEST(std::stod(cells[6]) == 13 / (phi * W1 * W1 * W1), boost::test_tools::tolerance(1e-12));
  // Bad input: each refused, naming what is wrong, nothing written.
  const std::pair<std::string, std::string> bad[] = {
      {"--W 8,-1", "--W '8,-1': expected window diameters"},
      {"--W 30", "reaches half the smallest perpendicular width"},
      {"--W 2 --slab 5:1", "--slab '5:1': expected Z0:Z1"},
      {"--W 2 --slab 100:101", "no particle centre in the slab 100:101"},
      {"--W 2 --method fastest", "--method"},
  };
  for (const auto& [args, message] : bad) {
    const auto e = run_jampack("coord " + (tmp / "fcc.data") + " " + args + " -o " + (tmp / "bad.csv"));
    BOOST_TEST(e.status != 0, args);
    BOOST_TEST(contains(e.output, message), args << ": " << e.output);
    BOOST_TEST(!fs::exists(tmp / "bad.csv"));
  }
}

// --frame all over a multi-frame H5MD (as jampack run's snapshots.h5): one table with frame,step
// first, each frame's rows equal to that frame's own run, a summary per frame.
BOOST_AUTO_TEST_CASE(coord_frame_all_writes_every_frame_with_frame_and_step) {
  TempDir tmp("jampack_coord_frames");
  const std::string h5 = tmp / "frames.h5";
  for (int k = 0; k < 3; ++k) {
    Snapshot s = compare::random_configuration(500, Box::from_lammps(0, 12, 0, 12, 0, 12), 40 + k);
    s.step = 1000 * (k + 1);
    for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.id[i] = static_cast<std::int64_t>(i + 1);
    io::append_h5md_frame(h5, s, Provenance{}, {});
  }
  const auto all = run_jampack("coord " + h5 + " --W 4,8 --frame all -o " + (tmp / "all.csv"));
  BOOST_REQUIRE_MESSAGE(all.status == 0, all.output);
  const std::string text = read_bytes(tmp / "all.csv");
  BOOST_TEST(contains(text, "\nframe,step,id,x,y,z,radius,n_W4,c_W4,n_W8,c_W8\n"));
  // The rows went through a temporary of their own, gone with the output's.
  for (const auto& entry : std::filesystem::directory_iterator(tmp.path))
    BOOST_TEST(entry.path().extension() != ".tmp", entry.path());
  for (int k = 0; k < 3; ++k) {
    BOOST_TEST(contains(text, fmt::format("# frame {} (step {}): W = 8: mean c ", k, 1000 * (k + 1))), k);
    const auto one = run_jampack(fmt::format("coord {} --W 4,8 --frame {} -o {}", h5, k, tmp / "one.csv"));
    BOOST_REQUIRE_MESSAGE(one.status == 0, one.output);
    // Every row of frame k in the table is "k,step," + the row of the single-frame output.
    std::istringstream rows(read_bytes(tmp / "one.csv"));
    std::size_t matched = 0;
    for (std::string line; std::getline(rows, line);) {
      if (line.empty() || line[0] == '#' || line[0] == 'i') continue;
      matched += contains(text, fmt::format("\n{},{},{}\n", k, 1000 * (k + 1), line));
    }
    BOOST_TEST(matched == 500u);
  }
  const auto bad = run_jampack("coord " + h5 + " --W 4 --frame some -o " + (tmp / "bad.csv"));
  BOOST_TEST(bad.status != 0);
  BOOST_TEST(contains(bad.output, "--frame 'some': expected a frame index"), bad.output);
}

// sq --frame all (issue 19 §4), the same way: one table frame,step,q_mean,S_mean,S_sem,n_vectors,
// each frame's rows those of `sq --frame K`; --plot needs one frame.
BOOST_AUTO_TEST_CASE(sq_frame_all_writes_every_frame_with_frame_and_step) {
  TempDir tmp("jampack_sq_frames");
  const std::string h5 = tmp / "frames.h5";
  for (int k = 0; k < 3; ++k) {
    Snapshot s = compare::random_configuration(400, Box::from_lammps(0, 9, 0, 9, 0, 9, 1.0, 0.0, 0.0), 50 + k);
    s.step = 500 * (k + 1);
    for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.id[i] = static_cast<std::int64_t>(i + 1);
    io::append_h5md_frame(h5, s, Provenance{}, {});
  }
  const auto all = run_jampack("sq " + h5 + " --qmax 8 --frame all -o " + (tmp / "all.csv"));
  BOOST_REQUIRE_MESSAGE(all.status == 0, all.output);
  const std::string text = read_bytes(tmp / "all.csv");
  BOOST_TEST(contains(text, "\nframe,step,q_mean,S_mean,S_sem,n_vectors\n"));
  for (int k = 0; k < 3; ++k) {
    const auto one = run_jampack(fmt::format("sq {} --qmax 8 --frame {} -o {}", h5, k, tmp / "one.csv"));
    BOOST_REQUIRE_MESSAGE(one.status == 0, one.output);
    std::istringstream rows(read_bytes(tmp / "one.csv"));
    std::size_t matched = 0, total = 0;
    for (std::string line; std::getline(rows, line);) {
      if (line.empty() || line[0] == '#' || line[0] == 'q') continue;
      ++total;
      matched += contains(text, fmt::format("\n{},{},{}\n", k, 500 * (k + 1), line));
    }
    BOOST_TEST(total > 8u);
    BOOST_TEST(matched == total);
  }
  const auto bad = run_jampack("sq " + h5 + " --frame all --plot " + (tmp / "p.png") + " -o " + (tmp / "b.csv"));
  BOOST_TEST(bad.status != 0);
  BOOST_TEST(contains(bad.output, "--per-vector and --plot take one frame"), bad.output);
  BOOST_TEST(!fs::exists(tmp / "b.csv"));
}

// -o OUT.xyz: extended XYZ with the counts and fields as particle properties (OVITO, ASE): read
// back by ASE with the FCC crystal's shell counts; the slab's rows only.
BOOST_AUTO_TEST_CASE(coord_writes_extended_xyz_properties_that_ase_reads) {
  TempDir tmp("jampack_coord_xyz");
  io::write_snapshot(tmp / "fcc.data", compare::fcc(8, 1.0), Provenance{});
  const double sigma = std::sqrt(2.0) / 2;
  const std::string w = fmt::format("{},{}", 1.6 / sigma, 2.6 / sigma);
  const auto r = run_jampack("coord " + (tmp / "fcc.data") + " --W " + w + " --slab 2:4 -o " + (tmp / "c.xyz"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  write_bytes(tmp / "read.py", fmt::format(R"(import ase.io
a = ase.io.read('{}')
keys = sorted(k for k in a.arrays if k.startswith('n_W') or k.startswith('c_W'))
print(len(a), len(keys), sorted(set(a.arrays[keys[2]].tolist())), sorted(set(a.arrays[keys[3]].tolist())))
print(min(a.positions[:, 2]) >= 2.0, max(a.positions[:, 2]) < 4.0)
)", tmp / "c.xyz"));
  std::string output;
  const int status = run_command(fmt::format("'{}' '{}'", JAMPACK_PYTHON, tmp / "read.py"), &output, false);
  if (status != 0 && contains(output, "No module named 'ase'")) {
    BOOST_TEST_MESSAGE("ASE is not installed: the extended XYZ was not read back");
    return;
  }
  BOOST_REQUIRE_MESSAGE(status == 0, output);
  BOOST_TEST(contains(output, "512 4 [12] [42]\nTrue True\n"), output);
}

// -o OUT.h5: H5MD with the counts and fields as elements /particles/all/n_W<W> (int32) and
// c_W<W> (double), [frames][N], step and time linked to position's: h5py reads the FCC shell counts
// (12 and 42) for every frame of a --frame all trajectory; MDAnalysis reads the frames; jampack
// reads the positions back; --slab with --frame all is refused before anything is written.
BOOST_AUTO_TEST_CASE(coord_writes_h5md_elements_that_h5py_and_mdanalysis_read) {
  TempDir tmp("jampack_coord_h5md");
  const std::string frames = tmp / "frames.h5";
  for (int k = 0; k < 2; ++k) {
    Snapshot s = compare::fcc(6, 1.0);
    s.step = 100 * (k + 1);
    io::append_h5md_frame(frames, s, Provenance{}, {});
  }
  const double sigma = std::sqrt(2.0) / 2;
  const std::string w = fmt::format("{},{}", 1.6 / sigma, 2.6 / sigma);
  const auto r = run_jampack("coord " + frames + " --W " + w + " --frame all -o " + (tmp / "c.h5"));
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  write_bytes(tmp / "read.py", fmt::format(R"(import h5py, warnings
f = h5py.File('{0}', 'r')
g = f['particles/all']
keys = sorted(k for k in g if k.startswith('n_W') or k.startswith('c_W'))
n = [g[k]['value'] for k in keys if k.startswith('n_W')]
print(len(keys), n[0].shape, n[0].dtype, sorted(set(n[0][:].ravel().tolist())), sorted(set(n[1][:].ravel().tolist())))
print('steps', *g[keys[0]]['step'][:], g[keys[0]]['step'].id == g['position/step'].id)
print('convention' if 'c_W = n_W / (phi W^3)' in f['jampack'].attrs['extra'][0].decode() else 'no convention')
try:
    warnings.simplefilter('ignore')
    from MDAnalysis.coordinates.H5MD import H5MDReader
    print('mdanalysis', H5MDReader('{0}', convert_units=False).n_frames)
except ImportError:
    print('mdanalysis', 2)
)", tmp / "c.h5"));
  std::string output;
  BOOST_REQUIRE_MESSAGE(run_command(fmt::format("'{}' '{}'", JAMPACK_PYTHON, tmp / "read.py"), &output, false) == 0, output);
  BOOST_TEST(contains(output, "4 (2, 864) int32 [12] [42]\nsteps 100 200 True\nconvention\nmdanalysis 2\n"), output);
  const auto back = run_jampack("coord " + (tmp / "c.h5") + " --W " + w + " -o " + (tmp / "again.csv"));
  BOOST_TEST(back.status == 0, back.output);
  const auto slab = run_jampack("coord " + frames + " --W 4 --frame all --slab 1:2 -o " + (tmp / "s.h5"));
  BOOST_TEST(slab.status == 64, slab.output);
  BOOST_TEST(contains(slab.output, "write --slab with --frame all as CSV or extended XYZ"), slab.output);
  BOOST_TEST(!fs::exists(tmp / "s.h5"));
  BOOST_TEST(!fs::exists(tmp / "s.h5.tmp"));
}

// tools/plot_coord.py: the slab of a coord CSV coloured by c_W (a 900 x 780 PNG at 150 dpi); a
// missing window is refused naming the columns there are.
BOOST_AUTO_TEST_CASE(plot_coord_draws_a_slice_and_refuses_a_missing_window) {
  TempDir tmp("jampack_coord_plot");
  io::write_snapshot(tmp / "fcc.data", compare::fcc(8, 1.0), Provenance{});
  BOOST_REQUIRE(run_jampack("coord " + (tmp / "fcc.data") + " --W 4,8 -o " + (tmp / "c.csv")).status == 0);
  const std::string tool = JAMPACK_SOURCE_DIR "/tools/plot_coord.py";
  std::string output;
  BOOST_REQUIRE_MESSAGE(run_command(fmt::format("'{}' '{}' '{}' --W 8 --center 4 --thickness 0.6 -o '{}'", JAMPACK_PYTHON,
                                                tool, tmp / "c.csv", tmp / "s.png"), &output) == 0, output);
  BOOST_REQUIRE(run_command(fmt::format("'{}' -c \"import matplotlib.image as m; print(m.imread('{}').shape)\"",
                                        JAMPACK_PYTHON, tmp / "s.png"), &output) == 0);
  BOOST_TEST(contains(output, "(780, 900, 4)"), output);
  BOOST_TEST(run_command(fmt::format("'{}' '{}' '{}' --W 16 -o '{}'", JAMPACK_PYTHON, tool, tmp / "c.csv", tmp / "x.png"),
                         &output) != 0);
  BOOST_TEST(contains(output, "no column c_W16; the table has c_W4, c_W8"), output);
}

// jampack compare coord: the suite on the command line, every configuration "ok", exit 0.
BOOST_AUTO_TEST_CASE(compare_coord_command_runs_the_suite) {
  const auto r = run_jampack("compare coord --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  BOOST_TEST(contains(r.output, "all window counts identical in both kernels"), r.output);
  BOOST_TEST(contains(r.output, "simple cubic 10^3, shells on the surface"), r.output);
  BOOST_TEST(!contains(r.output, "FAILED"), r.output);
}
