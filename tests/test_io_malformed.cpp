// File formats, malformed input: every reader names the file, the line (or dataset) and what was
// expected. Round trips and interoperation: test_io.cpp.
#define BOOST_TEST_MODULE io_malformed
#include <boost/test/unit_test.hpp>

#include "tests/io_fixtures.hpp"

using namespace jampack;
using namespace jampack::io_test;

// ---- Malformed input: each error names the file and the line (or dataset) ----

BOOST_AUTO_TEST_SUITE(dumb_inputs)

BOOST_AUTO_TEST_CASE(truncated_dump_names_file_and_missing_line) {
  TempDir dir;
  const std::string path = dir.file("truncated.dump");
  write_bytes(path, dump_text("id type x y z", {"1 1 1 1 1", "2 1 2 2 2", "3 1 3 3 3"}, 5));
  const std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path + ":13:"));  // line 13 would hold atom 4
  BOOST_TEST(contains(message, "end of file"));
  write_bytes(path, "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(path); }), path + ":4:"));
}

BOOST_AUTO_TEST_CASE(atom_count_mismatch_names_file_and_line) {
  TempDir dir;
  const std::string path = dir.file("count.dump");
  std::vector<std::string> lines{"1 1 1 1 1", "2 1 2 2 2", "3 1 3 3 3", "4 1 4 4 4"};
  write_bytes(path, dump_text("id type x y z", lines, 3));  // more lines than atoms
  std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path + ":13:"));
  // Fewer lines than atoms, then the next frame.
  write_bytes(path, dump_text("id type x y z", lines, 5) + dump_text("id type x y z", lines));
  io::ReadOptions first;
  first.frame = 0;
  message = input_error([&] { io::read_snapshot(path, first); });
  BOOST_TEST(contains(message, path + ":14:"));
  BOOST_TEST(contains(message, "found 4 before 'ITEM: TIMESTEP'"));
  // Data file: the header says 3 atoms, the Atoms section has 2.
  const std::string data = dir.file("count.data");
  write_bytes(data,
              "t\n\n3 atoms\n\nAtoms # sphere\n\n1 1 1 1 0 0 0\n2 1 1 1 0 0 0\n\nVelocities\n\n");
  message = input_error([&] { io::read_snapshot(data); });
  BOOST_TEST(contains(message, data + ":10:"));
  BOOST_TEST(contains(message, "expected 3 lines in the Atoms section"));
}

BOOST_AUTO_TEST_CASE(unknown_column_or_property_is_named) {
  TempDir dir;
  const std::string path = dir.file("column.dump");
  write_bytes(path, dump_text("id type x y z spin", {"1 1 1 1 1 0"}));
  const std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path + ":9:"));
  BOOST_TEST(contains(message, "'spin'"));
  const std::string xyz = dir.file("property.xyz");
  write_bytes(xyz,
              "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:forces:R:3\n1 0 0 0 "
              "0 0 0\n");
  const std::string m2 = input_error([&] { io::read_snapshot(xyz); });
  BOOST_TEST(contains(m2, xyz + ":2:"));
  BOOST_TEST(contains(m2, "'forces'"));
}

BOOST_AUTO_TEST_CASE(nan_coordinate_names_file_line_and_column) {
  TempDir dir;
  const std::string path = dir.file("nan.dump");
  write_bytes(path, dump_text("id type x y z", {"1 1 1 1 1", "2 1 2 nan 2"}));
  const std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path + ":11:7:"));
  BOOST_TEST(contains(message, "'y'"));
  const std::string xyz = dir.file("inf.xyz");
  write_bytes(xyz, "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3\n1 0 inf 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(xyz); }), xyz + ":3:5:"));
  const std::string data = dir.file("nan.data");
  write_bytes(data, "t\n\n1 atoms\n\nAtoms\n\n1 1 1 1 0 -nan 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(data); }), data + ":7:11:"));
}

BOOST_AUTO_TEST_CASE(impossible_box_names_file_and_lines) {
  TempDir dir;
  const std::string path = dir.file("box.dump");
  write_bytes(path, dump_text("id type x y z", {"1 1 1 1 1"}, -1, "0 10\n5 4\n0 10\n"));
  std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path + ":6-8"));
  BOOST_TEST(contains(message, "ly"));
  const std::string data = dir.file("box.data");
  write_bytes(data,
              "t\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n3 1 zlo zhi\n\nAtoms\n\n1 1 1 1 0 0 0\n");
  message = input_error([&] { io::read_snapshot(data); });
  BOOST_TEST(contains(message, data));
  BOOST_TEST(contains(message, "lines 4, 5, 6"));
  BOOST_TEST(contains(message, "lz"));
}

BOOST_AUTO_TEST_CASE(tilt_beyond_half_the_box_is_read_but_must_be_finite) {
  // LAMMPS writes such tilts with `box tilt large`; jampack reads them as they are.
  TempDir dir;
  const std::string path = dir.file("tilt.dump");
  const Box box = Box::from_lammps(0, 10, 0, 10, 0, 10, 8, -7, 6);
  const std::array<double, 6> b = io::dump_bounding_bounds(box);
  const std::string bounds =
      fmt::format("{} {} 8\n{} {} -7\n{} {} 6\n", b[0], b[1], b[2], b[3], b[4], b[5]);
  write_bytes(path, dump_text("id type x y z", {"1 1 1 1 1"}, -1, bounds,
                              "ITEM: BOX BOUNDS xy xz yz pp pp pp"));
  const Snapshot s = io::read_snapshot(path);
  BOOST_TEST((s.box == box));
  BOOST_TEST(!s.box.tilt_problem().empty());
  write_bytes(path, dump_text("id type x y z", {"1 1 1 1 1"}, -1, "0 10 inf\n0 10 0\n0 10 0\n",
                              "ITEM: BOX BOUNDS xy xz yz pp pp pp"));
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(path); }), path + ":6:"));
}

BOOST_AUTO_TEST_CASE(non_hdf5_file_with_h5_extension_is_named) {
  TempDir dir;
  const std::string path = dir.file("text.h5");
  write_bytes(path, "this is not HDF5\n");
  const std::string message = input_error([&] { io::read_snapshot(path); });
  BOOST_TEST(contains(message, path));
  BOOST_TEST(contains(message, "not an HDF5 file"));
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(dir.file("absent.h5")); }), "absent.h5"));
}

BOOST_AUTO_TEST_CASE(missing_h5md_dataset_is_named) {
  TempDir dir;
  const std::string h5 = dir.file("missing.h5");
  const std::string script = dir.file("delete.py");
  for (const std::string object :
       {"particles/all/position/value", "particles/all/box/edges", "h5md"}) {
    BOOST_TEST_CONTEXT(object) {
      io::write_snapshot(h5, random_snapshot(5, 13), test_provenance());
      write_bytes(script,
                  fmt::format("import h5py\nwith h5py.File('{}', 'r+') as f:\n    del f['{}']\n",
                              h5, object));
      std::string output;
      BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output) == 0,
                            output);
      const std::string message = input_error([&] { io::read_snapshot(h5); });
      BOOST_TEST(contains(message, h5 + ": /" + object));
    }
  }
  // A dataset of the wrong shape.
  io::write_snapshot(h5, random_snapshot(5, 13), test_provenance());
  write_bytes(
      script,
      fmt::format("import h5py\nwith h5py.File('{}', 'r+') as f:\n"
                  "    del f['particles/all/radius/value']\n"
                  "    f['particles/all/radius'].create_dataset('value', data=[[1.0, 2.0]])\n",
                  h5));
  BOOST_REQUIRE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script)) == 0);
  const std::string message = input_error([&] { io::read_snapshot(h5); });
  BOOST_TEST(contains(message, h5 + ": /particles/all/radius"));
  BOOST_TEST(contains(message, "expected [5] per sample"));
}

BOOST_AUTO_TEST_CASE(malformed_numbers_and_headers_name_file_and_line) {
  TempDir dir;
  const std::string dump = dir.file("bad.dump");
  write_bytes(dump, dump_text("id type x y z", {"1 1 1 1 1", "x2 1 2 2 2"}));
  std::string message = input_error([&] { io::read_snapshot(dump); });
  BOOST_TEST(contains(message, dump + ":11: expected 'id' (an integer), found 'x2'"));
  write_bytes(dump, dump_text("id type x y z", {"1 1 1 1 1 9"}));
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(dump); }), dump + ":10:"));
  write_bytes(dump, dump_text("id type x y", {"1 1 1 1"}));
  BOOST_TEST(
      contains(input_error([&] { io::read_snapshot(dump); }), "no complete set of positions"));
  write_bytes(dump, "");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(dump); }), dump + ": no frame"));
  const std::string data = dir.file("bad.data");
  write_bytes(data, "t\n\n1 atoms\n1 quarks\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(data); }),
                      data + ":4: unrecognised header line"));
  write_bytes(data, "t\n\n1 atoms\n\nAtoms # atomic\n\n1 1 0 0 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(data); }), "atom_style 'atomic'"));
  const std::string xyz = dir.file("bad.xyz");
  write_bytes(xyz, "2\nProperties=species:S:1:pos:R:3\n1 0 0 0\n1 0 0 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(xyz); }), xyz + ":2: expected Lattice"));
  write_bytes(xyz, "2\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3\n1 0 0 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(xyz); }), xyz + ":4:"));
  // A general lattice is rotated into LAMMPS form (tests/test_xyz.cpp); a left-handed one is not.
  write_bytes(xyz, "1\nLattice=\"1 1 0 0 1 0 0 0 -1\" Properties=species:S:1:pos:R:3\n1 0 0 0\n");
  BOOST_TEST(contains(input_error([&] { io::read_snapshot(xyz); }), xyz + ":2 (Lattice)"));
}

BOOST_AUTO_TEST_SUITE_END()
