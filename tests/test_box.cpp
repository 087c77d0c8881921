// Triclinic box: fractional/Cartesian maps, wrapping, minimum image, widths, reciprocal lattice.
#define BOOST_TEST_MODULE box
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "core/box.hpp"
#include "core/errors.hpp"

using namespace jampack;

namespace {
// Boxes with the largest tilts LAMMPS allows, of both signs, and an orthogonal one.
std::vector<Box> test_boxes() {
  return {Box::from_lammps(0, 10, 0, 10, 0, 10),
          Box::from_lammps(-2, 8, 1, 13, 3, 12, 5.0, -5.0, 6.0),
          Box::from_lammps(0, 7, 0, 9, 0, 5, -3.5, 3.5, -4.5),
          Box::from_lammps(1.5, 4.25, -1, 2, 0, 30, 0.3, 1.2, -0.9)};
}
}  // namespace

BOOST_AUTO_TEST_SUITE(box)

BOOST_AUTO_TEST_CASE(fractional_cartesian_round_trip_at_large_tilts) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-3, 3);
  for (const Box& b : test_boxes())
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d r(u(rng) * b.lx(), u(rng) * b.ly(), u(rng) * b.lz());
      const Eigen::Vector3d back = b.to_cartesian(b.to_fractional(r));
      BOOST_TEST((back - r).norm() <= 1e-13 * (1 + r.norm()));
    }
}

BOOST_AUTO_TEST_CASE(wrap_lands_in_cell_and_image_flags_restore_position) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-4, 4);
  for (const Box& b : test_boxes())
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d r = b.origin() + Eigen::Vector3d(u(rng) * b.lx(), u(rng) * b.ly(),
                                                             u(rng) * b.lz());
      Eigen::Vector3i n;
      const Eigen::Vector3d w = b.wrap(r, &n);
      const Eigen::Vector3d s = b.to_fractional(w);
      for (int a = 0; a < 3; ++a) {
        BOOST_TEST(s(a) >= -1e-15);
        BOOST_TEST(s(a) < 1.0 + 1e-15);
      }
      BOOST_TEST((w + b.matrix() * n.cast<double>() - r).norm() <= 1e-12 * (1 + r.norm()));
    }
}

BOOST_AUTO_TEST_CASE(minimum_image_is_shortest_over_all_images) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (const Box& b : test_boxes())
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d d(u(rng) * b.lx(), u(rng) * b.ly(), u(rng) * b.lz());
      const Eigen::Vector3d m = b.minimum_image(d);
      // m differs from d by a lattice vector ...
      const Eigen::Vector3d n = b.inverse() * (m - d);
      for (int a = 0; a < 3; ++a) BOOST_TEST(std::abs(n(a) - std::round(n(a))) < 1e-9);
      // ... and no image within +-3 cells is shorter (brute force).
      double best = INFINITY;
      for (int x = -3; x <= 3; ++x)
        for (int y = -3; y <= 3; ++y)
          for (int z = -3; z <= 3; ++z)
            best = std::min(best, (m + b.matrix() * Eigen::Vector3d(x, y, z)).norm());
      BOOST_TEST(m.norm() <= best + 1e-12);
    }
}

BOOST_AUTO_TEST_CASE(in_plane_minimum_image_is_shortest_over_the_a_b_images) {
  // A bed between z walls: images only along a and b; d_z is never changed.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-2, 2);
  for (const Box& b : test_boxes())
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d d(u(rng) * b.lx(), u(rng) * b.ly(), u(rng) * b.lz());
      const Eigen::Vector3d m = b.minimum_image(d, /*periodic_z=*/false);
      BOOST_TEST(m(2) == d(2));
      const Eigen::Vector3d n = b.inverse() * (m - d);
      BOOST_TEST(std::abs(n(2)) < 1e-12);
      for (int a = 0; a < 2; ++a) BOOST_TEST(std::abs(n(a) - std::round(n(a))) < 1e-9);
      double best = INFINITY;
      for (int x = -3; x <= 3; ++x)
        for (int y = -3; y <= 3; ++y)
          best = std::min(best, (m + b.matrix() * Eigen::Vector3d(x, y, 0)).norm());
      BOOST_TEST(m.norm() <= best + 1e-12);
      // With periodic z it is the 3-D minimum image.
      BOOST_TEST((b.minimum_image(d, true) - b.minimum_image(d)).norm() == 0.0);
    }
}

BOOST_AUTO_TEST_CASE(perpendicular_widths_are_face_distances) {
  const Box b = Box::from_lammps(0, 10, 0, 8, 0, 6, 4, -3, 2);
  const Eigen::Vector3d w = b.perpendicular_widths();
  // w_z = lz exactly (a, b span the x-y plane); w_x * |b x c| = V.
  BOOST_TEST(w(2) == 6.0, boost::test_tools::tolerance(1e-14));
  const Eigen::Matrix3d H = b.matrix();
  BOOST_TEST(w(0) * H.col(1).cross(H.col(2)).norm() == b.volume(),
             boost::test_tools::tolerance(1e-14));
  const Box o = Box::from_lammps(0, 3, 0, 4, 0, 5);
  BOOST_TEST(o.perpendicular_widths()(0) == 3.0);
  BOOST_TEST(o.perpendicular_widths()(1) == 4.0);
}

BOOST_AUTO_TEST_CASE(reciprocal_vectors_are_dual_to_edges) {
  for (const Box& b : test_boxes()) {
    const Eigen::Matrix3d P = b.reciprocal().transpose() * b.matrix();
    BOOST_TEST((P - 2 * std::numbers::pi * Eigen::Matrix3d::Identity()).norm() < 1e-12);
  }
  // The closed form of analysis-methods.md §1 for upper-triangular H.
  const Box b = Box::from_lammps(0, 10, 0, 8, 0, 6, 4, -3, 2);
  const double tp = 2 * std::numbers::pi;
  const Eigen::Vector3d b1 = b.reciprocal().col(0);
  BOOST_TEST(b1(0) == tp / 10, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(b1(1) == -tp * 4 / (10 * 8), boost::test_tools::tolerance(1e-14));
  BOOST_TEST(b1(2) == tp * (4 * 2 - 8 * -3) / (10 * 8 * 6), boost::test_tools::tolerance(1e-14));
}

BOOST_AUTO_TEST_CASE(impossible_boxes_are_refused_with_the_field_named) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  BOOST_TEST(message([] { Box::from_lammps(5, 1, 0, 1, 0, 1, 0, 0, 0, "f.data"); }).find("lx") !=
             std::string::npos);
  BOOST_TEST(message([] { Box::from_lammps(0, 1, 0, 1, 0, NAN, 0, 0, 0, "f.data"); })
                 .find("zhi") != std::string::npos);
  BOOST_TEST(message([] { Box::from_lammps(0, 1, 0, 1, 0, 1, 0, 0, 0, "f.data"); }) ==
             "no error");
  const Box wide = Box::from_lammps(0, 10, 0, 10, 0, 10, 6, 0, 0);
  BOOST_TEST(wide.tilt_problem().find("xy") != std::string::npos);
  BOOST_TEST(Box::from_lammps(0, 10, 0, 10, 0, 10, 5, -5, 5).tilt_problem().empty());
}

BOOST_AUTO_TEST_SUITE_END()
