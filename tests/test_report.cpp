// jampack report (issue 19 §5): the report of a folder of packings and of a jampack run output is
// the same files the single commands write, its table holds their numbers, commands.sh remakes
// them, and bad folders are refused before any work.
#define BOOST_TEST_MODULE report
#include <boost/test/unit_test.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <regex>
#include <string>

#include "core/io/snapshot_io.hpp"
#include "tests/fixtures.hpp"

using namespace jampack::testing;
namespace fs = std::filesystem;

namespace {

// The table rows of a CSV (its # provenance lines, which hold paths and times, left out).
std::string table_of(const std::string& path) {
  std::istringstream in(read_bytes(path));
  std::string line, out;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') out += line + "\n";
  return out;
}

// The value of a JSON number key, as written.
std::string json_number(const std::string& path, const std::string& key) {
  const std::string text = read_bytes(path);
  std::smatch m;
  const std::regex re("\"" + key + "\"\\s*:\\s*([-+0-9.eE]+)");
  BOOST_REQUIRE_MESSAGE(std::regex_search(text, m, re), path << " has no number " << key << ":\n" << text);
  return m[1];
}

// Width and height of a PNG (its IHDR chunk).
std::pair<unsigned, unsigned> png_size(const std::string& path) {
  const std::string b = read_bytes(path);
  BOOST_REQUIRE_MESSAGE(b.size() > 24 && b.compare(1, 3, "PNG") == 0, path << " is not a PNG");
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(b[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[at + 2])) << 8) | static_cast<unsigned char>(b[at + 3]);
  };
  return {be32(16), be32(20)};
}

const std::string kPacking = JAMPACK_SOURCE_DIR "/tests/data/jam_N1000_mus0.3.data";

}  // namespace

// A folder with one packing in two formats: every product of the report equals the single
// command's (tables row for row, fit and prepeak numbers as written), the two copies give the same
// tables, the page shows the numbers, W = 16 and 32 are left out of the 9.4-sigma box with a
// note, and commands.sh run again remakes the same tables.
BOOST_AUTO_TEST_CASE(report_of_a_folder_is_the_single_commands) {
  TempDir tmp("jampack_report");
  const std::string dir = tmp / "packings";
  fs::create_directories(dir);
  fs::copy_file(kPacking, dir + "/a_data.data");
  BOOST_REQUIRE(run_jampack("convert " + kPacking + " " + dir + "/b_h5.h5").status == 0);
  write_bytes(dir + "/notes.txt", "not a packing: left out\n");
  const auto r = run_jampack("report " + dir + " -o " + (tmp / "rep") + " --threads 2 --prepeak-range 0.5:4");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  BOOST_TEST(contains(r.output, "2 packings"), r.output);
  const std::string rep = tmp / "rep";
  for (const char* name : {"a_data", "b_h5"}) {
    BOOST_TEST_CONTEXT(name) {
      const std::string d = rep + "/" + name;
      for (const char* f : {"sq.csv", "fit.json", "coord.csv", "rdf.csv", "sq.png", "sq_lowq.png", "coord_W8.png", "rdf.png"})
        BOOST_TEST(fs::exists(d + "/" + f), d << "/" << f << " missing");
      BOOST_TEST(!fs::exists(d + "/coord_W16.png"));
      BOOST_TEST((png_size(d + "/sq.png") == std::pair<unsigned, unsigned>(900, 600)));
    }
  }
  // The single commands on the same packing give the same rows and numbers.
  BOOST_REQUIRE(run_jampack("sq " + kPacking + " -o " + (tmp / "sq.csv") + " --threads 1").status == 0);
  BOOST_TEST(table_of(tmp / "sq.csv") == table_of(rep + "/a_data/sq.csv"));
  BOOST_TEST(table_of(rep + "/b_h5/sq.csv") == table_of(rep + "/a_data/sq.csv"));
  BOOST_REQUIRE(run_jampack("fit " + (tmp / "sq.csv") + " --q-range 1:4 -o " + (tmp / "fit.json")).status == 0);
  for (const char* key : {"A", "A_err", "B", "B_err", "chi2_dof", "n_bins"})
    BOOST_TEST(json_number(tmp / "fit.json", key) == json_number(rep + "/a_data/fit.json", key), key);
  BOOST_REQUIRE(run_jampack("coord " + kPacking + " --W 8 -o " + (tmp / "coord.csv")).status == 0);
  BOOST_TEST(table_of(tmp / "coord.csv") == table_of(rep + "/b_h5/coord.csv"));
  BOOST_REQUIRE(run_jampack("rdf " + kPacking + " -o " + (tmp / "rdf.csv")).status == 0);
  BOOST_TEST(table_of(tmp / "rdf.csv") == table_of(rep + "/a_data/rdf.csv"));
  const auto p = run_jampack("prepeak " + (tmp / "sq.csv") + " --q-range 0.5:4 --fit " + (tmp / "fit.json") + " -o " +
                             (tmp / "prepeak.json"));
  const bool found = fs::exists(rep + "/a_data/prepeak.json");
  BOOST_TEST((p.status == 0) == found, p.output);

  // The page: the fit's A as the report writes it, the left-out windows, every figure.
  const std::string page = read_bytes(rep + "/index.html");
  const double A = std::stod(json_number(tmp / "fit.json", "A"));
  BOOST_TEST(contains(page, fmt::format("<td>{:.5g} &plusmn;", A)), page);
  BOOST_TEST(contains(page, "W = 16,32 left out"), page);
  for (const char* png : {"sq_all.png", "sq_all_lowq.png", "rdf_all.png", "a_data/coord_W8.png", "b_h5/rdf.png"})
    BOOST_TEST(contains(page, fmt::format("<img src=\"{}\"", png)), png);
  BOOST_TEST(!contains(page, "notes"));
  BOOST_TEST(!contains(page, "class=\"fail\""), page);

  // commands.sh remakes the same tables.
  fs::remove(rep + "/a_data/sq.csv");
  fs::remove(rep + "/b_h5/coord.csv");
  std::string out;
  BOOST_REQUIRE_MESSAGE(run_command("bash '" + rep + "/commands.sh'", &out) == 0, out);
  BOOST_TEST(table_of(tmp / "sq.csv") == table_of(rep + "/a_data/sq.csv"));
  BOOST_TEST(table_of(tmp / "coord.csv") == table_of(rep + "/b_h5/coord.csv"));

  // A second report replaces the first (an earlier report: index.html); a folder that is not a
  // report is refused before any work, and nothing is written there.
  const auto again = run_jampack("report " + dir + " -o " + rep + " --W 8");
  BOOST_TEST(again.status == 0, again.output);
  BOOST_TEST(!fs::exists(rep + ".tmp-" ) );
  fs::create_directories(tmp / "busy");
  write_bytes(tmp / "busy/keep.txt", "mine\n");
  const auto busy = run_jampack("report " + dir + " -o " + (tmp / "busy"));
  BOOST_TEST(busy.status == 6, busy.output);
  BOOST_TEST(contains(busy.output, "is not an earlier report"), busy.output);
  BOOST_TEST(read_bytes(tmp / "busy/keep.txt") == "mine\n");
  for (const fs::directory_entry& e : fs::directory_iterator(tmp.path))
    BOOST_TEST(e.path().filename().string().find(".tmp-") == std::string::npos, e.path());
}

// A jampack run output: the final packing's analysis, the thermo figure (4 panels, 900 x 1125) and
// S(q) of every snapshot frame (frame,step columns, one block per frame; step counts over the
// whole run: compress steps 1000, 2000 after 500 relax steps).
BOOST_AUTO_TEST_CASE(report_of_a_run_output_has_thermo_and_snapshots) {
  TempDir tmp("jampack_report_run");
  write_bytes(tmp / "case.toml", frictional_scene() + R"([initial]
kind = "random"
n = 300
phi0 = 0.05
[[stage]]
kind = "relax"
gamma = 1.0
steps = 500
zero_velocities = true
[[stage]]
kind = "compress"
barostat = "nose_hoover"
couple = "tri"
pdamp = 12.0
ptemp = 0.01
drag = 0.2
pressure = 1e-5
ke_tol = 1e-30
p_tol = 1e-30
max_steps = 2000
[output]
thermo_every = 250
snapshots = [1000, 2000]
)");
  const auto run = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "run") + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(run.status == 0, run.output);
  const auto r = run_jampack("report " + (tmp / "run") + " --threads 2");
  BOOST_REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string rep = tmp / "run/report";
  BOOST_TEST((png_size(rep + "/thermo.png") == std::pair<unsigned, unsigned>(900, 1125)));
  BOOST_TEST(fs::exists(rep + "/sq_snapshots.png"));
  BOOST_TEST(fs::exists(rep + "/final/sq.csv"));
  const std::string frames = table_of(rep + "/sq_snapshots.csv");
  BOOST_TEST(frames.rfind("frame,step,q_mean,S_mean,S_sem,n_vectors\n0,1500,", 0) == 0, frames);
  BOOST_TEST(contains(frames, "\n1,2500,"), frames);
  const std::string page = read_bytes(rep + "/index.html");
  BOOST_TEST(contains(page, "(a jampack run output)"), page);
  BOOST_TEST(contains(page, "<img src=\"thermo.png\""), page);
  BOOST_TEST(contains(page, "/final.h5</code>"), page);
}

// A poured bed (periodic in x and y, open above): its coordination slice lies in the middle of its
// centres, not of its box, whose top is the pour's highest layer (the slice found no centre there).
BOOST_AUTO_TEST_CASE(report_of_a_poured_bed_slices_the_bed) {
  TempDir tmp("jampack_report_bed");
  write_bytes(tmp / "case.toml", frictional_scene() + R"([walls]
zlo = 0.0
tangential = "none"
[gravity]
acceleration = [0.0, 0.0, -1e-3]
[initial]
kind = "empty"
box_xy = [8.0, 8.0]
[[stage]]
kind = "pour"
n = 200
batch = 100
drop_height = 10.0
settle_ke = 1e-10
max_steps = 200000
[output]
thermo_every = 1000
)");
  const auto run = run_jampack("run " + (tmp / "case.toml") + " -o " + (tmp / "run") + " --no-check --threads 2");
  BOOST_REQUIRE_MESSAGE(run.status == 0, run.output);
  const jampack::Snapshot bed = jampack::io::read_snapshot(tmp / "run/final.h5");
  double z_top = 0;
  for (std::size_t i = 0; i < bed.particles.size(); ++i) z_top = std::max(z_top, bed.particles.position[3 * i + 2]);
  // The box's middle lies more than the slice's half thickness (2 sigma) above every centre.
  BOOST_REQUIRE_MESSAGE(0.5 * (bed.box.zlo() + bed.box.zhi()) > z_top + 2,
                        "box z " << bed.box.zlo() << ".." << bed.box.zhi() << ", highest centre " << z_top);
  const auto r = run_jampack("report " + (tmp / "run") + " --W 4 --threads 2");
  BOOST_TEST_MESSAGE(r.output);
  BOOST_TEST(r.status == 0);
  const std::string rep = tmp / "run/report";
  BOOST_TEST(fs::exists(rep + "/final/coord_W4.png"));
  BOOST_TEST(contains(read_bytes(rep + "/commands.sh"), "--center"));
}

// Refusals before any work: not a folder, no packing in it, a corrupt packing named, a missing
// output parent, a bad window list.
BOOST_AUTO_TEST_CASE(report_refuses_bad_folders) {
  TempDir tmp("jampack_report_bad");
  const auto not_dir = run_jampack("report " + kPacking);
  BOOST_TEST(not_dir.status == 2, not_dir.output);
  BOOST_TEST(contains(not_dir.output, "not a folder"), not_dir.output);
  fs::create_directories(tmp / "empty");
  write_bytes(tmp / "empty/readme.md", "nothing\n");
  const auto empty = run_jampack("report " + (tmp / "empty"));
  BOOST_TEST(empty.status == 2, empty.output);
  BOOST_TEST(contains(empty.output, "no packing file"), empty.output);
  BOOST_TEST(!fs::exists(tmp / "empty/report"));
  fs::create_directories(tmp / "broken");
  write_bytes(tmp / "broken/x.data", "LAMMPS data file\n\n12 atoms\n");
  const auto broken = run_jampack("report " + (tmp / "broken"));
  BOOST_TEST(broken.status == 2, broken.output);
  BOOST_TEST(contains(broken.output, "x.data"), broken.output);
  BOOST_TEST(!fs::exists(tmp / "broken/report"));
  fs::create_directories(tmp / "ok");
  fs::copy_file(kPacking, tmp / "ok/p.data");
  const auto parent = run_jampack("report " + (tmp / "ok") + " -o " + (tmp / "missing/rep"));
  BOOST_TEST(parent.status == 6, parent.output);
  const auto windows = run_jampack("report " + (tmp / "ok") + " --W 8,-1");
  BOOST_TEST(windows.status == 64, windows.output);
  BOOST_TEST(contains(windows.output, "--W 8,-1"), windows.output);
  BOOST_TEST(!fs::exists(tmp / "ok/report"));
}
