// File formats: round trips, conversions, files written by LAMMPS, readers other than jampack
// (h5py, MDAnalysis, LAMMPS itself when installed). Malformed input: test_io_malformed.cpp.
#define BOOST_TEST_MODULE io
#include <boost/test/unit_test.hpp>

#include "tests/io_fixtures.hpp"
#include "core/io/h5md_frames.hpp"

using namespace jampack;
using namespace jampack::io_test;

BOOST_AUTO_TEST_SUITE(io_formats)

BOOST_AUTO_TEST_CASE(format_names_and_extensions_are_recognised) {
  BOOST_TEST((io::format_from_path("a/b.dump") == io::Format::lammps_dump));
  BOOST_TEST((io::format_from_path("run.lammpstrj.gz") == io::Format::lammps_dump));
  BOOST_TEST((io::format_from_path("jam.data") == io::Format::lammps_data));
  BOOST_TEST((io::format_from_path("x.H5") == io::Format::h5md));
  BOOST_TEST((io::format_from_path("x.h5md") == io::Format::h5md));
  BOOST_TEST((io::format_from_path("x.extxyz") == io::Format::xyz));
  BOOST_TEST((io::parse_format("lammpstrj") == io::Format::lammps_dump));
  for (io::Format f : all_formats) BOOST_TEST((io::parse_format(io::format_name(f)) == f));
  BOOST_TEST(contains(input_error([] { io::format_from_path("dir.v2/file"); }), "dir.v2/file"));
  BOOST_TEST(contains(input_error([] { io::parse_format("pdb"); }), "pdb"));
}

BOOST_AUTO_TEST_CASE(round_trip_is_bit_for_bit_in_every_format) {
  TempDir dir;
  const Snapshot original = random_snapshot(300, 1);
  BOOST_TEST(std::abs(original.box.xy()) > 0);
  for (io::Format f : all_formats) {
    BOOST_TEST_CONTEXT("format " << io::format_name(f)) {
      const std::string path = dir.file(std::string("round_trip") + extension(f));
      io::write_snapshot(path, original, test_provenance());
      const Snapshot back = io::read_snapshot(path);
      check_same(original, back, stores(f));
      // Reading and writing again reproduces the file (provenance aside, which is the same here).
      io::write_snapshot(path + "2" + extension(f), back, test_provenance());
      if (f != io::Format::h5md)
        BOOST_TEST(read_bytes(path) == read_bytes(path + "2" + extension(f)));
    }
  }
}

BOOST_AUTO_TEST_CASE(box_read_from_a_lammps_file_is_written_back_exactly) {
  // Many boxes as LAMMPS readers get them from dump and data files, origins on both sides of 0:
  // the bounds jampack writes read back to the same Box (core/io/lammps_box.hpp).
  std::mt19937_64 rng(15);
  int dump_misses = 0, data_misses = 0;
  for (int k = 0; k < 20000; ++k) {
    const Box box = random_lammps_box(rng);
    const std::array<double, 6> d =
        io::bounds_from_bounding(io::dump_bounding_bounds(box), box.xy(), box.xz(), box.yz());
    const std::array<double, 6> b = io::lammps_bounds(box);
    dump_misses += !(
        Box::from_lammps(d[0], d[1], d[2], d[3], d[4], d[5], box.xy(), box.xz(), box.yz()) == box);
    data_misses += !(
        Box::from_lammps(b[0], b[1], b[2], b[3], b[4], b[5], box.xy(), box.xz(), box.yz()) == box);
  }
  BOOST_TEST(dump_misses == 0);
  BOOST_TEST(data_misses == 0);
}

BOOST_AUTO_TEST_CASE(any_box_reads_back_within_one_ulp_of_its_lammps_bounds) {
  // A box not born in a LAMMPS file (origin and edges chosen freely) may need a bound that no
  // double states exactly (core/io/lammps_box.hpp); it then reads back within one ulp.
  TempDir dir;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int exact = 0;
  const int boxes = 100;
  for (int k = 0; k < boxes; ++k) {
    Eigen::Matrix3d H;
    H << 5 + 10 * u(rng), 0, 0, 0, 5 + 10 * u(rng), 0, 0, 0, 5 + 10 * u(rng);
    H(0, 1) = 0.5 * H(0, 0) * (2 * u(rng) - 1);
    H(0, 2) = 0.5 * H(0, 0) * (2 * u(rng) - 1);
    H(1, 2) = 0.5 * H(1, 1) * (2 * u(rng) - 1);
    Snapshot s;
    s.box = Box::from_matrix(
        Eigen::Vector3d(-30 + 60 * u(rng), -30 + 60 * u(rng), -30 + 60 * u(rng)), H);
    s.particles.resize(1);
    for (io::Format f : {io::Format::lammps_dump, io::Format::lammps_data}) {
      const std::string path = dir.file(std::string("box") + extension(f));
      io::write_snapshot(path, s, test_provenance());
      const Box back = io::read_snapshot(path).box;
      exact += back == s.box;
      // Within one ulp of the largest number involved: the bound, the bound stated in the file (a
      // dump's bounding bound) and the edge length that LAMMPS readers compute as hi - lo.
      const std::array<double, 6> stated =
          f == io::Format::lammps_dump ? io::dump_bounding_bounds(s.box) : io::lammps_bounds(s.box);
      const std::array<double, 6> exact_bounds = io::lammps_bounds(s.box),
                                  read_bounds = io::lammps_bounds(back);
      for (int k = 0; k < 6; ++k) {
        const double scale =
            std::max({std::abs(stated[k]), std::abs(exact_bounds[k]), H(k / 2, k / 2)});
        BOOST_TEST(std::abs(read_bounds[k] - exact_bounds[k]) <=
                   std::numeric_limits<double>::epsilon() * scale);
      }
      BOOST_TEST(back.xy() == s.box.xy());
      BOOST_TEST(back.xz() == s.box.xz());
      BOOST_TEST(back.yz() == s.box.yz());
    }
  }
  BOOST_TEST_MESSAGE(exact << " of " << 2 * boxes << " free boxes read back bit for bit");
}

BOOST_AUTO_TEST_CASE(convert_between_all_pairs_of_formats_keeps_what_both_store) {
  TempDir dir;
  const Snapshot original = random_snapshot(200, 2);
  for (io::Format from : all_formats)
    for (io::Format to : all_formats) {
      BOOST_TEST_CONTEXT(io::format_name(from) << " -> " << io::format_name(to)) {
        const std::string a = dir.file(std::string("from") + extension(from));
        const std::string b = dir.file(std::string("to") + extension(to));
        io::write_snapshot(a, original, test_provenance());
        io::write_snapshot(b, io::read_snapshot(a), test_provenance());
        const Snapshot back = io::read_snapshot(b);
        const Stores x = stores(from), y = stores(to);
        check_same(original, back, {x.density && y.density, x.periodic && y.periodic});
        if (!x.periodic || !y.periodic)
          BOOST_TEST((back.periodic == std::array<bool, 3>{true, true, true}));
      }
    }
}

BOOST_AUTO_TEST_CASE(jampack_convert_command_converts_and_exits_2_on_bad_input) {
  TempDir dir;
  const std::string out = dir.file("jam.h5");
  std::string output;
  BOOST_TEST(
      run(fmt::format("'{}' convert '{}' '{}'", JAMPACK_BINARY, sample_data, out), &output) == 0);
  BOOST_TEST_MESSAGE(output);
  const Snapshot a = io::read_snapshot(sample_data), b = io::read_snapshot(out);
  check_same(a, b, {true, true});
  BOOST_TEST(run(fmt::format("'{}' convert --from xyz --to dump --frame 0 '{}' '{}'",
                             JAMPACK_BINARY, sample_data, dir.file("x.dump")),
                 &output) == 2);
  BOOST_TEST(contains(output, sample_data));
  BOOST_TEST(!fs::exists(dir.file("x.dump")));
}

BOOST_AUTO_TEST_CASE(reads_the_data_file_written_by_lammps) {
  const Snapshot s = io::read_snapshot(sample_data);
  const Particles& p = s.particles;
  BOOST_TEST(p.size() == 1000u);
  BOOST_TEST(s.step == 834000);
  // The header's bounds exactly (13.878496188435726 23.532523079747698 xlo xhi, ...).
  BOOST_TEST(s.box.xlo() == 13.878496188435726);
  BOOST_TEST(s.box.xhi() == 23.532523079747698);
  BOOST_TEST(s.box.ylo() == 13.861151103647373);
  BOOST_TEST(s.box.yhi() == 23.549868164534452);
  BOOST_TEST(s.box.zlo() == 13.892237468451317);
  BOOST_TEST(s.box.zhi() == 23.51878179972946);
  BOOST_TEST(s.box.xy() == -0.009288469548972871);
  BOOST_TEST(s.box.xz() == 0.04214867403290958);
  BOOST_TEST(s.box.yz() == 0.025008412567516305);
  // First Atoms line: 7 1
  // 1 1.909859317102744 19.808425342434404 18.111201239380843 17.359482518064272 0 0 0
  BOOST_TEST(p.id[0] == 7);
  BOOST_TEST(p.id[1] == 9);  // file order, not sorted
  BOOST_TEST(p.type[0] == 1);
  BOOST_TEST(p.radius[0] == 0.5);
  BOOST_TEST(p.density[0] == 1.909859317102744);
  BOOST_TEST(p.position[0] == 19.808425342434404);
  BOOST_TEST(p.position[1] == 18.111201239380843);
  BOOST_TEST(p.position[2] == 17.359482518064272);
  BOOST_TEST(
      (std::vector<int>(p.image.begin() + 3, p.image.begin() + 6) == std::vector<int>{0, 0, -1}));
  // Velocities line of id 7: vx ... wz
  BOOST_TEST(p.velocity[0] == 4.403829568559358e-07);
  BOOST_TEST(p.omega[2] == -1.746993608108727e-05);
  // Mass 1 per sphere: density 6/pi for diameter 1.
  BOOST_TEST(p.density[0] * 4.0 / 3.0 * std::numbers::pi * 0.125 == 1.0,
             boost::test_tools::tolerance(1e-15));
  // Written again, the Atoms and Velocities sections are the same text as LAMMPS wrote.
  TempDir dir;
  io::write_snapshot(dir.file("again.data"), s, test_provenance());
  const std::string ours = read_bytes(dir.file("again.data")), theirs = read_bytes(sample_data);
  BOOST_TEST(ours.substr(ours.find("Atoms # sphere")) ==
             theirs.substr(theirs.find("Atoms # sphere")));
}

BOOST_AUTO_TEST_CASE(data_file_sections_in_any_order_match_velocities_by_id) {
  TempDir dir;
  const std::string path = dir.file("shuffled.data");
  write_bytes(path,
              "title\n\n2 atoms\n2 atom types\n0 4 xlo xhi\n0 5 ylo yhi\n0 6 zlo zhi\n\n"
              "Velocities\n\n5 1 2 3 4 5 6\n3 -1 -2 -3 -4 -5 -6\n\n"
              "Masses\n\n1 1.0\n2 2.0\n\n"
              "Atoms # sphere\n\n3 2 1.0 1.5 1 1 1\n5 1 0.5 2.0 2 2 2  # a comment\n");
  const Snapshot s = io::read_snapshot(path);
  BOOST_TEST((s.particles.id == std::vector<std::int64_t>{3, 5}));
  BOOST_TEST((s.particles.velocity == std::vector<double>{-1, -2, -3, 1, 2, 3}));
  BOOST_TEST((s.particles.omega == std::vector<double>{-4, -5, -6, 4, 5, 6}));
  BOOST_TEST((s.particles.radius == std::vector<double>{0.5, 0.25}));
  BOOST_TEST(!s.particles.has_image());
  BOOST_TEST(s.box.lz() == 6.0);
}

BOOST_AUTO_TEST_CASE(dump_positions_scaled_unwrapped_and_shuffled_columns_agree) {
  TempDir dir;
  const Snapshot s = random_snapshot(50, 3);
  const Particles& p = s.particles;
  const Eigen::Matrix3d& H = s.box.matrix();
  const jampack::testing::DumpColumnVariants d = jampack::testing::dump_column_variants(s);
  write_bytes(dir.file("xs.dump"),
              dump_text("xs ys zs id type ix iy iz", d.scaled, -1, d.bounds, d.box_item));
  write_bytes(dir.file("xu.dump"),
              dump_text("type zu id mass yu xu c_contacts", d.unwrapped, -1, d.bounds, d.box_item));
  write_bytes(dir.file("xsu.dump"),
              dump_text("id xsu ysu zsu", d.scaled_unwrapped, -1, d.bounds, d.box_item));
  const Snapshot from_scaled = io::read_snapshot(dir.file("xs.dump"));
  const Snapshot from_unwrapped = io::read_snapshot(dir.file("xu.dump"));
  const Snapshot from_scaled_unwrapped = io::read_snapshot(dir.file("xsu.dump"));
  BOOST_TEST((from_scaled.box == s.box));
  BOOST_TEST((from_scaled.periodic == s.periodic));
  BOOST_TEST(from_scaled.particles.id == p.id, boost::test_tools::per_element());
  BOOST_TEST(from_unwrapped.particles.id == p.id, boost::test_tools::per_element());
  BOOST_TEST(from_scaled.particles.image == p.image, boost::test_tools::per_element());
  BOOST_TEST(!from_unwrapped.particles.has_image());  // unwrapped positions include the images
  const double tolerance = 1e-13 * s.box.max_edge();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d r(&p.position[3 * i]);
    const Eigen::Vector3d n(p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    const Eigen::Vector3d u = r + H * n;
    BOOST_TEST((Eigen::Vector3d(&from_scaled.particles.position[3 * i]) - r).norm() <= tolerance);
    BOOST_TEST((Eigen::Vector3d(&from_unwrapped.particles.position[3 * i]) - u).norm() == 0.0);
    BOOST_TEST((Eigen::Vector3d(&from_scaled_unwrapped.particles.position[3 * i]) - u).norm() <=
               8 * tolerance);
    BOOST_TEST(from_scaled.particles.type[i] == p.type[i]);
  }
  BOOST_TEST(from_scaled_unwrapped.particles.type[0] == 1);  // no type column
}

BOOST_AUTO_TEST_CASE(two_frame_dump_selects_the_requested_frame) {
  TempDir dir;
  Snapshot first = random_snapshot(20, 4), second = random_snapshot(30, 5);
  first.step = 1000;
  second.step = 2000;
  second.time = 0;  // no ITEM: TIME in the second frame
  io::write_snapshot(dir.file("a.dump"), first, test_provenance());
  io::write_snapshot(dir.file("b.dump"), second, test_provenance());
  const std::string path = dir.file("two.lammpstrj");
  write_bytes(path, read_bytes(dir.file("a.dump")) + read_bytes(dir.file("b.dump")) + "\n\n");
  io::ReadOptions o;
  BOOST_TEST(io::read_snapshot(path).step == 2000);  // default: the last frame
  o.frame = 0;
  check_same(first, io::read_snapshot(path, o), stores(io::Format::lammps_dump));
  o.frame = 1;
  check_same(second, io::read_snapshot(path, o), stores(io::Format::lammps_dump));
  o.frame = -2;
  BOOST_TEST(io::read_snapshot(path, o).step == 1000);
  o.frame = 2;
  const std::string message = input_error([&] { io::read_snapshot(path, o); });
  BOOST_TEST(contains(message, path));
  BOOST_TEST(contains(message, "frame 2"));
}

BOOST_AUTO_TEST_CASE(two_frame_xyz_and_h5md_select_the_requested_frame) {
  TempDir dir;
  Snapshot first = random_snapshot(20, 6), second = random_snapshot(20, 7);
  first.step = 10;
  second.step = 20;
  io::write_snapshot(dir.file("a.xyz"), first, test_provenance());
  io::write_snapshot(dir.file("b.xyz"), second, test_provenance());
  write_bytes(dir.file("two.xyz"), read_bytes(dir.file("a.xyz")) + read_bytes(dir.file("b.xyz")));
  io::ReadOptions o;
  o.frame = 0;
  check_same(first, io::read_snapshot(dir.file("two.xyz"), o), stores(io::Format::xyz));
  check_same(second, io::read_snapshot(dir.file("two.xyz")), stores(io::Format::xyz));
  // H5MD: h5py appends the second frame's position, velocity and box to a jampack file (only
  // those: the other elements are linked to the same steps and are then missing at step 20).
  const std::string h5 = dir.file("two.h5");
  io::write_snapshot(h5, first, test_provenance());
  const std::string script = dir.file("append.py");
  std::string rows;
  for (std::size_t i = 0; i < 60; ++i) rows += fmt::format("{},", second.particles.position[i]);
  write_bytes(script, fmt::format(R"(import h5py, numpy as np
f = h5py.File('{}', 'r+')
g = f['particles/all']
pos = np.array([{}]).reshape(20, 3)
for name in ['position', 'box/edges', 'box/offset']:
    del g[name + '/step']
    del g[name + '/time']
v = g['position/value']; v.resize(2, axis=0); v[1] = pos
for name in ['box/edges', 'box/offset']:
    v = g[name + '/value']; v.resize(2, axis=0); v[1] = v[0]
g['position'].create_dataset('step', data=np.array([10, 20]))
g['position'].create_dataset('time', data=np.array([0.5, 1.5]))
for name in ['box/edges', 'box/offset']:
    g[name]['step'] = g['position/step']
    g[name]['time'] = g['position/time']
for name in ['id', 'species', 'velocity', 'image', 'radius', 'density', 'omega']:
    del g[name]
)",
                                  h5, rows));
  std::string output;
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output) == 0,
                        output);
  const Snapshot last = io::read_snapshot(h5);
  BOOST_TEST(last.step == 20);
  BOOST_TEST(last.time == 1.5);
  BOOST_TEST(last.particles.position == std::vector<double>(second.particles.position.begin(),
                                                            second.particles.position.begin() + 60),
             boost::test_tools::per_element());
  BOOST_TEST((last.box == first.box));
  o.frame = 0;
  BOOST_TEST(io::read_snapshot(h5, o).particles.position == first.particles.position,
             boost::test_tools::per_element());
}

// jampack run's snapshots.h5 (core/io/h5md_frames.hpp): frames appended one at a time read back
// exactly, frame by frame, in jampack, h5py and MDAnalysis; a frame that does not fit is refused
// and leaves the file as it was; a restart cuts the frames after its checkpoint.
BOOST_AUTO_TEST_CASE(h5md_trajectory_grows_frame_by_frame_and_is_cut_on_restart) {
  TempDir dir;
  const std::string h5 = dir.file("snapshots.h5");
  std::vector<Snapshot> frames;
  for (unsigned k = 0; k < 3; ++k) {
    Snapshot s = random_snapshot(20, 30 + k);
    s.particles.id = random_snapshot(20, 30).particles.id;  // the same particles in every frame
    s.step = 100 * (k + 1);
    s.time = 3.0 * (k + 1);
    frames.push_back(s);
    io::append_h5md_frame(h5, s, test_provenance(), {{"stage", 2}, {"stage_step", 10 * (k + 1)}});
  }
  const auto frame = [&](long k) {
    io::ReadOptions o;
    o.frame = k;
    return io::read_snapshot(h5, o);
  };
  for (long k = 0; k < 3; ++k) {
    const Snapshot back = frame(k);
    check_same(frames[k], back, stores(io::Format::h5md));
    BOOST_TEST(back.step == frames[k].step);
    BOOST_TEST(back.time == frames[k].time);
  }
  const std::string script = dir.file("read.py");
  write_bytes(script, fmt::format(R"(import h5py
f = h5py.File('{}', 'r')
g = f['particles/all']
print('shape', *g['position/value'].shape)
print('steps', *g['position/step'][:])
print('stage_step', *f['observables/stage_step/value'][:])
print('stage', *f['observables/stage/value'][:])
print('linked', f['observables/stage/step'].id == g['position/step'].id, g['velocity/step'].id == g['position/step'].id)
print('x', repr(float(g['position/value'][2, 5, 1])))
try:
    import warnings
    warnings.simplefilter('ignore')
    from MDAnalysis.coordinates.H5MD import H5MDReader
    r = H5MDReader('{}', convert_units=False)
    print('mdanalysis', r.n_frames, repr(float(r[1].positions[5][1])))
except ImportError:
    pass
)",
                                  h5, h5));
  std::string output;
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output) == 0, output);
  BOOST_TEST(contains(output, "shape 3 20 3\n"), output);
  BOOST_TEST(contains(output, "steps 100 200 300\n"), output);
  BOOST_TEST(contains(output, "stage_step 10 20 30\n"), output);
  BOOST_TEST(contains(output, "stage 2 2 2\n"), output);
  BOOST_TEST(contains(output, "linked True True\n"), output);
  BOOST_TEST(contains(output, fmt::format("x {}\n", frames[2].particles.position[16])), output);
  if (contains(output, "mdanalysis"))  // float32 in MDAnalysis
    BOOST_TEST(contains(output, "mdanalysis 3 "), output);
  else
    BOOST_TEST_MESSAGE("MDAnalysis is not installed: its multi-frame H5MD reading was not tried");

  // Frames that do not fit: each refused naming the file and what differs; the file stays whole.
  const std::string before = read_bytes(h5);
  Snapshot late = frames[0];
  late.step = 300;
  Snapshot bigger = random_snapshot(21, 40);
  bigger.step = 400;
  Snapshot no_velocity = frames[1];
  no_velocity.step = 400;
  no_velocity.particles.velocity.clear();
  const std::pair<const Snapshot*, std::string> bad[] = {
      {&late, "a frame at step 300 cannot follow the last frame's step 300"},
      {&bigger, "differs from the earlier frames'"},
      {&no_velocity, "velocity/value: the earlier frames have it, the new frame has not"}};
  for (const auto& [s, message] : bad) {
    try {
      io::append_h5md_frame(h5, *s, test_provenance(), {{"stage", 2}, {"stage_step", 40}});
      BOOST_ERROR("accepted: " << message);
    } catch (const InputError& e) {
      BOOST_TEST(contains(e.what(), message), e.what());
      BOOST_TEST(contains(e.what(), h5), e.what());
    }
    BOOST_TEST(read_bytes(h5) == before);
  }
  Snapshot next = frames[0];
  next.step = 400;
  BOOST_CHECK_THROW(io::append_h5md_frame(h5, next, test_provenance(), {{"stage", 2}}), InputError);
  BOOST_TEST(read_bytes(h5) == before);

  // A restart from step 250: frames 100 and 200 stay, then the run writes 300 again.
  BOOST_TEST(io::truncate_h5md_frames(h5, 250) == 2u);
  BOOST_CHECK_THROW(frame(2), InputError);
  check_same(frames[1], frame(1), stores(io::Format::h5md));
  io::append_h5md_frame(h5, frames[2], test_provenance(), {{"stage", 2}, {"stage_step", 30}});
  check_same(frames[2], frame(2), stores(io::Format::h5md));
  BOOST_TEST(io::truncate_h5md_frames(h5, 300) == 3u);
  BOOST_TEST(io::truncate_h5md_frames(h5, 99) == 0u);
  BOOST_TEST(!std::filesystem::exists(h5));
}

BOOST_AUTO_TEST_CASE(h5md_fixed_step_storage_is_read) {
  // H5MD 1.1 "fixed step and time storage": scalar increments, the first value in `offset`.
  TempDir dir;
  Snapshot s = random_snapshot(10, 14);
  const std::string h5 = dir.file("fixed.h5");
  io::write_snapshot(h5, s, test_provenance());
  const std::string script = dir.file("fixed.py");
  write_bytes(script, fmt::format(R"(import h5py, numpy as np
f = h5py.File('{}', 'r+')
g = f['particles/all']
del g['position/step'], g['position/time']
g['position/step'] = np.int64(100)
g['position/step'].attrs['offset'] = np.int64(5000)
g['position/time'] = 0.25
g['position/time'].attrs['offset'] = 2.0
for name in ['box/edges', 'box/offset', 'id', 'species', 'velocity', 'image', 'radius', 'density', 'omega']:
    del g[name + '/step'], g[name + '/time']
    g[name]['step'] = g['position/step']
    g[name]['time'] = g['position/time']
)",
                                  h5));
  std::string output;
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output) == 0,
                        output);
  const Snapshot back = io::read_snapshot(h5);
  BOOST_TEST(back.step == 5000);
  BOOST_TEST(back.time == 2.0);
  s.step = back.step;
  s.time = back.time;
  check_same(s, back, stores(io::Format::h5md));
}

BOOST_AUTO_TEST_CASE(gzip_text_files_read_the_same_as_plain) {
  TempDir dir;
  const Snapshot s = random_snapshot(100, 8);
  for (io::Format f : {io::Format::lammps_dump, io::Format::lammps_data, io::Format::xyz}) {
    BOOST_TEST_CONTEXT("format " << io::format_name(f)) {
      const std::string plain = dir.file(std::string("plain") + extension(f));
      const std::string packed = plain + ".gz";
      io::write_snapshot(plain, s, test_provenance());
      io::write_snapshot(packed, s, test_provenance());
      const std::string bytes = read_bytes(packed);
      BOOST_TEST((bytes.size() > 2 && bytes[0] == '\x1f' && bytes[1] == '\x8b'));  // gzip magic
      check_same(io::read_snapshot(plain), io::read_snapshot(packed), {true, true});
      // A gzip stream cut short is an error, not a short file.
      const std::string cut = dir.file(std::string("cut") + extension(f) + ".gz");
      write_bytes(cut, bytes.substr(0, bytes.size() / 2));
      BOOST_TEST(contains(input_error([&] { io::read_snapshot(cut); }), cut));
    }
  }
}

BOOST_AUTO_TEST_CASE(h5md_written_by_jampack_reads_in_h5py_and_mdanalysis) {
  TempDir dir;
  const Snapshot s = random_snapshot(40, 9);
  const std::string h5 = dir.file("snapshot.h5");
  io::write_snapshot(h5, s, test_provenance());
  const std::string script = dir.file("read.py");
  write_bytes(script, fmt::format(R"(import h5py
f = h5py.File('{}', 'r')
print('version', *f['h5md'].attrs['version'])
print('creator', f['h5md/creator'].attrs['name'].decode())
g = f['particles/all']
print('dimension', g['box'].attrs['dimension'])
print('boundary', *[b.decode() for b in g['box'].attrs['boundary']])
print('edges', *[repr(float(x)) for x in g['box/edges/value'][0].ravel()])
print('offset', *[repr(float(x)) for x in g['box/offset/value'][0]])
print('position', *[repr(float(x)) for x in g['position/value'][0, 1]])
print('id', *g['id/value'][0, :3])
print('step', int(g['position/step'][0]), repr(float(g['position/time'][0])))
print('linked', g['box/edges/step'].id == g['position/step'].id, g['image/time'].id == g['position/time'].id)
)",
                                  h5));
  std::string output;
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output) == 0,
                        output);
  // Each line: a label, then values; numbers are compared as doubles (Python's repr reads back).
  std::map<std::string, std::vector<std::string>> got;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string label, word;
    words >> label;
    while (words >> word) got[label].push_back(word);
  }
  const auto numbers = [&](const std::string& label) {
    std::vector<double> v;
    for (const auto& w : got[label]) v.push_back(std::stod(w));
    return v;
  };
  const Eigen::Matrix3d& H = s.box.matrix();
  const auto& p = s.particles;
  std::vector<double> edges, offset, position;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) edges.push_back(H(j, i));  // rows: a, b, c
    offset.push_back(s.box.origin()(i));
    position.push_back(p.position[3 + i]);
  }
  BOOST_TEST((got["version"] == std::vector<std::string>{"1", "1"}));
  BOOST_TEST((got["creator"] == std::vector<std::string>{"jampack"}));
  BOOST_TEST((got["dimension"] == std::vector<std::string>{"3"}));
  BOOST_TEST((got["boundary"] == std::vector<std::string>{"periodic", "periodic", "none"}));
  BOOST_TEST(numbers("edges") == edges, boost::test_tools::per_element());
  BOOST_TEST(numbers("offset") == offset, boost::test_tools::per_element());
  BOOST_TEST(numbers("position") == position, boost::test_tools::per_element());
  BOOST_TEST((numbers("id") == std::vector<double>(p.id.begin(), p.id.begin() + 3)));
  BOOST_TEST((numbers("step") == std::vector<double>{static_cast<double>(s.step), s.time}));
  BOOST_TEST((got["linked"] == std::vector<std::string>{"True", "True"}));

  write_bytes(script, fmt::format(R"(import warnings
warnings.simplefilter('ignore')
try:
    from MDAnalysis.coordinates.H5MD import H5MDReader
except ImportError:
    print('skip')
    raise SystemExit
import MDAnalysis
from MDAnalysis.coordinates.H5MD import H5MDWriter
ts = H5MDReader('{0}', convert_units=False)[0]
print(*[repr(float(x)) for x in ts.positions[1]])
print(*[repr(float(x)) for x in ts.dimensions])
u = MDAnalysis.Universe.empty(len(ts.positions), trajectory=True)
u.atoms.positions = ts.positions
u.dimensions = ts.dimensions
with H5MDWriter('{1}', len(ts.positions), convert_units=False) as w:
    w.write(u.atoms)
)",
                                  h5, dir.file("mdanalysis.h5")));
  BOOST_REQUIRE_MESSAGE(run(fmt::format("'{}' '{}'", JAMPACK_PYTHON, script), &output, false) == 0,
                        output);
  if (contains(output, "skip")) {
    BOOST_TEST_MESSAGE("MDAnalysis is not installed: its H5MD reader was not tried");
    return;
  }
  std::istringstream in(output);
  double x[3], dimensions[6];
  for (double& v : x) in >> v;
  for (double& v : dimensions) in >> v;
  BOOST_REQUIRE_MESSAGE(in, output);
  for (int k = 0; k < 3; ++k)
    BOOST_TEST(x[k] == p.position[3 + k], boost::test_tools::tolerance(1e-6));
  const Eigen::Vector3d a = H.col(0), b = H.col(1), c = H.col(2);
  const double degrees = 180 / std::numbers::pi;
  const double expected_dimensions[6] = {a.norm(),
                                         b.norm(),
                                         c.norm(),
                                         std::acos(b.dot(c) / (b.norm() * c.norm())) * degrees,
                                         std::acos(a.dot(c) / (a.norm() * c.norm())) * degrees,
                                         std::acos(a.dot(b) / (a.norm() * b.norm())) * degrees};
  for (int k = 0; k < 6; ++k)
    BOOST_TEST(dimensions[k] == expected_dimensions[k], boost::test_tools::tolerance(1e-5));
  // And the file MDAnalysis writes from that (float32, group 'trajectory', variable-length
  // UTF-8 boundary strings, no box offset) reads in jampack.
  const Snapshot back = io::read_snapshot(dir.file("mdanalysis.h5"));
  BOOST_TEST(back.particles.size() == p.size());
  BOOST_TEST((back.box.matrix() - H).norm() <= 1e-5 * H.norm());
  for (std::size_t i = 0; i < 3 * p.size(); ++i)
    BOOST_TEST(back.particles.position[i] == p.position[i], boost::test_tools::tolerance(1e-6));
}

BOOST_AUTO_TEST_CASE(lammps_reads_the_data_file_and_dump_jampack_writes) {
  if (run("command -v lmp") != 0) {
    BOOST_TEST_MESSAGE("LAMMPS (lmp) is not installed: the LAMMPS cross-check was not run");
    return;
  }
  TempDir dir;
  Snapshot s = random_snapshot(200, 10);
  s.periodic = {true, true, true};
  s.particles.image.assign(s.particles.image.size(), 0);  // LAMMPS would rewrap moved images
  io::write_snapshot(dir.file("ours.data"), s, test_provenance());
  Snapshot moved = s;  // a second state for read_dump to bring in
  for (double& x : moved.particles.velocity) x *= -2;
  moved.step = 777;
  io::write_snapshot(dir.file("ours.dump"), moved, test_provenance());
  write_bytes(dir.file("in.check"), fmt::format(R"(units lj
atom_style sphere
boundary p p p
read_data {0}/ours.data
write_dump all custom {0}/lammps.dump id type radius x y z ix iy iz vx vy vz omegax omegay omegaz modify format float %.17g
read_dump {0}/ours.dump 777 x y z vx vy vz box yes replace yes
write_data {0}/lammps.data
)",
                                                dir.path.string()));
  std::string output;
  const int status =
      run(fmt::format("cd '{}' && lmp -in in.check -log none -screen none", dir.path.string()),
          &output);
  BOOST_REQUIRE_MESSAGE(status == 0, output);
  // LAMMPS's dump of our data file: LAMMPS's own triclinic bounding bounds and ordering.
  const Snapshot dumped = io::read_snapshot(dir.file("lammps.dump"));
  BOOST_TEST((dumped.box == s.box));
  std::vector<std::size_t> order(s.particles.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = static_cast<std::size_t>(
        std::find(s.particles.id.begin(), s.particles.id.end(), dumped.particles.id[i]) -
        s.particles.id.begin());
  const double tolerance = 1e-13 * s.box.max_edge();  // LAMMPS maps triclinic atoms through s
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t j = order[i];
    BOOST_REQUIRE(j < s.particles.size());
    BOOST_TEST(dumped.particles.radius[i] == s.particles.radius[j]);
    for (int k = 0; k < 3; ++k) {
      BOOST_TEST(std::abs(dumped.particles.position[3 * i + k] - s.particles.position[3 * j + k]) <=
                 tolerance);
      BOOST_TEST(dumped.particles.velocity[3 * i + k] == s.particles.velocity[3 * j + k]);
      BOOST_TEST(dumped.particles.omega[3 * i + k] == s.particles.omega[3 * j + k]);
    }
  }
  // LAMMPS's data file after read_dump of our dump: our bounding bounds give LAMMPS the same box.
  const Snapshot data = io::read_snapshot(dir.file("lammps.data"));
  BOOST_TEST((data.box == s.box));
  BOOST_TEST(data.step == 777);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto j = static_cast<std::size_t>(
        std::find(s.particles.id.begin(), s.particles.id.end(), data.particles.id[i]) -
        s.particles.id.begin());
    BOOST_REQUIRE(j < s.particles.size());
    // LAMMPS keeps the mass, density times volume, and writes back mass / volume.
    BOOST_TEST(data.particles.density[i] == s.particles.density[j],
               boost::test_tools::tolerance(1e-15));
    for (int k = 0; k < 3; ++k)
      BOOST_TEST(data.particles.velocity[3 * i + k] == moved.particles.velocity[3 * j + k]);
  }
}

BOOST_AUTO_TEST_CASE(failed_write_leaves_the_existing_file_intact) {
  TempDir dir;
  const std::string path = dir.file("keep.data");
  const Snapshot good = random_snapshot(10, 11);
  io::write_snapshot(path, good, test_provenance());
  const std::string before = read_bytes(path);
  // Arrays that disagree: caught before the file system is touched.
  Snapshot mismatched = good;
  mismatched.particles.velocity.pop_back();
  BOOST_TEST(contains(input_error([&] { io::write_snapshot(path, mismatched, test_provenance()); }),
                      path));
  // A value the format cannot hold, found half-way through writing the temporary file.
  Snapshot type_zero = good;
  type_zero.particles.type[5] = 0;
  BOOST_TEST(contains(input_error([&] { io::write_snapshot(path, type_zero, test_provenance()); }),
                      "type 0"));
  BOOST_TEST(read_bytes(path) == before);
  BOOST_TEST(!fs::exists(path + ".tmp"));
  // An unwritable place: an output error, not an input error.
  BOOST_TEST(contains(output_error([&] {
                        io::write_snapshot(dir.file("no/such/dir/x.h5"), good, test_provenance());
                      }),
                      "no/such/dir/x.h5"));
}

BOOST_AUTO_TEST_CASE(h5md_file_is_the_same_bytes_for_the_same_snapshot) {
  TempDir dir;
  const Snapshot s = random_snapshot(30, 12);
  io::write_snapshot(dir.file("a.h5"), s, test_provenance());
  io::write_snapshot(dir.file("b.h5"), s, test_provenance());
  BOOST_TEST(read_bytes(dir.file("a.h5")) == read_bytes(dir.file("b.h5")));
}

BOOST_AUTO_TEST_CASE(empty_snapshot_round_trips) {
  TempDir dir;
  Snapshot s;
  s.box = Box::from_lammps(0, 1, 0, 2, 0, 3);
  for (io::Format f : all_formats) {
    const std::string path = dir.file(std::string("empty") + extension(f));
    io::write_snapshot(path, s, test_provenance());
    const Snapshot back = io::read_snapshot(path);
    BOOST_TEST(back.particles.size() == 0u);
    BOOST_TEST((back.box == s.box));
  }
}

BOOST_AUTO_TEST_SUITE_END()
