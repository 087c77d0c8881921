#include "core/io/lammps_dump.hpp"

#include <array>
#include <fmt/format.h>
#include <optional>
#include <vector>

#include "core/errors.hpp"
#include "core/io/frames.hpp"
#include "core/io/lammps_box.hpp"
#include "core/io/text_reader.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

// What a dump column holds. Each x, y, z triple is consecutive so that `column - first` is the
// axis.
// clang-format off
enum class Column : int {
  skip, id, type, radius, diameter,
  x, y, z, xs, ys, zs, xu, yu, zu, xsu, ysu, zsu,
  ix, iy, iz, vx, vy, vz, omegax, omegay, omegaz
};
constexpr int operator-(Column a, Column b) { return static_cast<int>(a) - static_cast<int>(b); }
constexpr Column operator+(Column a, int k) { return static_cast<Column>(static_cast<int>(a) + k); }

struct NamedColumn {
  std::string_view name;
  Column column;
};
constexpr NamedColumn column_names[] = {
    {"id", Column::id},         {"type", Column::type},     {"radius", Column::radius},
    {"diameter", Column::diameter},
    {"x", Column::x},           {"y", Column::y},           {"z", Column::z},
    {"xs", Column::xs},         {"ys", Column::ys},         {"zs", Column::zs},
    {"xu", Column::xu},         {"yu", Column::yu},         {"zu", Column::zu},
    {"xsu", Column::xsu},       {"ysu", Column::ysu},       {"zsu", Column::zsu},
    {"ix", Column::ix},         {"iy", Column::iy},         {"iz", Column::iz},
    {"vx", Column::vx},         {"vy", Column::vy},         {"vz", Column::vz},
    {"omegax", Column::omegax}, {"omegay", Column::omegay}, {"omegaz", Column::omegaz}};
// clang-format on
// Standard dump custom per-atom quantities that jampack does not keep (LAMMPS doc, dump command).
constexpr std::string_view skipped_columns[] = {
    "mol", "proc", "procp1",  "element", "mass",    "q",        "mux",
    "muy", "muz",  "mu",      "fx",      "fy",      "fz",       "tqx",
    "tqy", "tqz",  "angmomx", "angmomy", "angmomz", "heatflow", "temperature"};
// Computes, fixes, variables and custom per-atom properties: c_ID, f_ID, v_name, i_name, d_name...
constexpr std::string_view skipped_prefixes[] = {"c_", "f_", "v_", "i_", "d_", "i2_", "d2_"};
// Position column sets in order of preference.
constexpr Column position_sets[] = {Column::x, Column::xs, Column::xu, Column::xsu};

std::optional<Column> column_of(std::string_view name) {
  for (const auto& c : column_names)
    if (c.name == name) return c.column;
  for (const auto& s : skipped_columns)
    if (s == name) return Column::skip;
  for (const auto& p : skipped_prefixes)
    if (name.starts_with(p) && name.size() > p.size()) return Column::skip;
  return std::nullopt;
}

struct FrameHeader {
  std::int64_t step = 0;
  double time = 0;
  std::int64_t atoms = -1;
  bool has_box = false;
  Box box;
  std::array<bool, 3> periodic{true, true, true};
  std::vector<Column> columns;    // per dump column; unused ones are Column::skip
  std::vector<std::string> what;  // per dump column, for messages: "'x' (a number)"
  Column positions = Column::x;   // first column of the position set in use
  bool image = false, velocity = false, omega = false, radius = false;
  long atoms_line = 0;  // line of ITEM: ATOMS
};

// Boundary flags of one axis: "pp" periodic; two of f, s, m non-periodic (LAMMPS doc, boundary).
bool periodic_from_flag(const LineCursor& lines, std::string_view flag) {
  const auto valid = [](char c) { return c == 'p' || c == 'f' || c == 's' || c == 'm'; };
  if (flag.size() != 2 || !valid(flag[0]) || !valid(flag[1]) ||
      ((flag[0] == 'p') != (flag[1] == 'p')))
    lines.fail(fmt::format(
        "expected boundary flags pp, ff, fs, fm, ... in ITEM: BOX BOUNDS, found '{}'", flag));
  return flag[0] == 'p';
}

void read_box(LineCursor& lines, std::string_view rest, FrameHeader& h) {
  FieldCursor words = lines.fields(rest);
  std::vector<std::string_view> tokens;
  while (!words.at_end()) tokens.push_back(words.next_token("box keyword"));
  std::size_t k = 0;
  const bool triclinic =
      tokens.size() >= 3 && tokens[0] == "xy" && tokens[1] == "xz" && tokens[2] == "yz";
  if (triclinic) k = 3;
  if (tokens.size() == k + 3) {
    for (int axis = 0; axis < 3; ++axis)
      h.periodic[axis] = periodic_from_flag(lines, tokens[k + axis]);
  } else if (tokens.size() != k) {  // no flags at all: dumps of old LAMMPS versions, periodic
    lines.fail(fmt::format(
        "expected 'ITEM: BOX BOUNDS [xy xz yz] pp pp pp' (general triclinic 'abc origin' boxes are "
        "not supported), found 'ITEM: BOX BOUNDS {}'",
        trim(rest)));
  }
  const long first_line = lines.line_number() + 1;
  std::array<double, 6> bounds{};
  std::array<double, 3> tilt{0, 0, 0};  // the bounds lines carry xy, xz, yz in this order
  const char* axis_name[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    FieldCursor f =
        lines.fields(lines.next_line(fmt::format("the {} bounds of the box", axis_name[axis])));
    bounds[2 * axis] =
        f.next_double(fmt::format("{}lo{} (a number)", axis_name[axis], triclinic ? "_bound" : ""));
    bounds[2 * axis + 1] =
        f.next_double(fmt::format("{}hi{} (a number)", axis_name[axis], triclinic ? "_bound" : ""));
    if (triclinic) tilt[axis] = f.next_double("a tilt factor (a number)");
    f.expect_end(triclinic ? "lo_bound hi_bound tilt" : "lo hi");
  }
  if (triclinic) bounds = bounds_from_bounding(bounds, tilt[0], tilt[1], tilt[2]);
  h.box = Box::from_lammps(
      bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5], tilt[0], tilt[1], tilt[2],
      fmt::format("{}:{}-{} (ITEM: BOX BOUNDS)", lines.path(), first_line, lines.line_number()));
  h.has_box = true;
}

// Chooses which columns are read (positions, image flags, radius) from the names on ITEM: ATOMS.
void read_columns(const LineCursor& lines, std::string_view rest, FrameHeader& h) {
  FieldCursor words = lines.fields(rest);
  std::vector<std::string_view> names;
  while (!words.at_end()) names.push_back(words.next_token("column name"));
  std::array<bool, static_cast<int>(Column::omegaz) + 1> present{};
  for (std::string_view name : names) {
    const std::optional<Column> c = column_of(name);
    if (!c)
      lines.fail(fmt::format(
          "unknown dump column '{}' in ITEM: ATOMS; expected id type x y z xs ys zs xu yu zu xsu "
          "ysu "
          "zsu ix iy iz radius diameter vx vy vz omegax omegay omegaz, or a skipped standard "
          "quantity (mass, fx, q, c_*, f_*, v_*, ...)",
          name));
    if (*c != Column::skip && present[static_cast<int>(*c)])
      lines.fail(fmt::format("dump column '{}' appears twice in ITEM: ATOMS", name));
    present[static_cast<int>(*c)] = true;
    h.columns.push_back(*c);
    const bool integer = *c == Column::id || *c == Column::type || *c == Column::ix ||
                         *c == Column::iy || *c == Column::iz;
    h.what.push_back(fmt::format("'{}' ({})", name, integer ? "an integer" : "a number"));
  }
  const auto has = [&](Column c) { return present[static_cast<int>(c)]; };
  const auto triple = [&](Column first, const char* names3) {
    const int n = has(first) + has(first + 1) + has(first + 2);
    if (n != 0 && n != 3) lines.fail(fmt::format("dump columns {} must appear together", names3));
    return n == 3;
  };
  bool found = false;
  for (Column set : position_sets)
    if (has(set) && has(set + 1) && has(set + 2)) {
      h.positions = set;
      found = true;
      break;
    }
  if (!found)
    lines.fail(
        "ITEM: ATOMS has no complete set of positions; expected x y z, xs ys zs, xu yu zu or "
        "xsu ysu zsu");
  const bool unwrapped = h.positions == Column::xu || h.positions == Column::xsu;
  h.image = triple(Column::ix, "ix iy iz") && !unwrapped;
  h.velocity = triple(Column::vx, "vx vy vz");
  h.omega = triple(Column::omegax, "omegax omegay omegaz");
  h.radius = has(Column::radius) || has(Column::diameter);
  for (Column& c : h.columns) {
    const bool other_position =
        c >= Column::x && c <= Column::zsu && (c - h.positions < 0 || c - h.positions > 2);
    if (other_position || (!h.image && c >= Column::ix && c <= Column::iz) ||
        (c == Column::diameter && has(Column::radius)))
      c = Column::skip;
  }
}

// Reads the items of one frame up to and including its ITEM: ATOMS line. Returns false if the text
// ends (blank lines aside) before the frame's first item.
bool read_frame_header(LineCursor& lines, FrameHeader& h, bool after_frame) {
  h = FrameHeader{};
  bool started = false, have_step = false;
  for (;;) {
    std::string_view line;
    if (!started) {
      if (!lines.try_next_line(line)) return false;
    } else {
      line = lines.next_line("ITEM: ATOMS");
    }
    const std::string_view item_line = trim(line);
    if (item_line.empty() && !started) continue;
    if (!item_line.starts_with("ITEM:"))
      lines.fail(fmt::format("expected an ITEM: line{}, found '{}'",
                             after_frame ? " (has the previous frame more atom lines than its "
                                           "NUMBER OF ATOMS?)"
                                         : "",
                             item_line.substr(0, 60)));
    started = true;
    const std::string_view item = trim(item_line.substr(5));
    if (item == "UNITS") {
      lines.next_line("the unit style after ITEM: UNITS");
    } else if (item == "TIME") {
      FieldCursor f = lines.fields(lines.next_line("the time after ITEM: TIME"));
      h.time = f.next_double("the time (a number)");
      f.expect_end("the time");
    } else if (item == "TIMESTEP") {
      FieldCursor f = lines.fields(lines.next_line("the timestep after ITEM: TIMESTEP"));
      h.step = f.next_int64("the timestep (an integer)");
      f.expect_end("the timestep");
      have_step = true;
    } else if (item == "NUMBER OF ATOMS") {
      FieldCursor f = lines.fields(lines.next_line("the number of atoms"));
      h.atoms = f.next_int64("the number of atoms (an integer)");
      if (h.atoms < 0)
        lines.fail(fmt::format("expected a number of atoms >= 0, found {}", h.atoms));
      f.expect_end("the number of atoms");
    } else if (item.starts_with("BOX BOUNDS")) {
      read_box(lines, item.substr(10), h);
    } else if (item == "ATOMS" || item.starts_with("ATOMS ")) {
      const char* missing = !have_step    ? "ITEM: TIMESTEP"
                            : h.atoms < 0 ? "ITEM: NUMBER OF ATOMS"
                            : !h.has_box  ? "ITEM: BOX BOUNDS"
                                          : nullptr;
      if (missing) lines.fail(fmt::format("ITEM: ATOMS before {} in this frame", missing));
      h.atoms_line = lines.line_number();
      read_columns(lines, item.substr(5), h);
      return true;
    } else {
      lines.fail(
          fmt::format("unknown 'ITEM: {}'; expected TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS, "
                      "ATOMS, TIME or UNITS",
                      item));
    }
  }
}

Snapshot read_atoms(LineCursor& lines, const FrameHeader& h) {
  Snapshot s;
  s.box = h.box;
  s.step = h.step;
  s.time = h.time;
  s.periodic = h.periodic;
  Particles& p = s.particles;
  const auto n = static_cast<std::size_t>(h.atoms);
  p.resize(n);
  if (h.radius) resize_large(p.radius, n);
  if (h.image) resize_large(p.image, 3 * n);
  if (h.velocity) resize_large(p.velocity, 3 * n);
  if (h.omega) resize_large(p.omega, 3 * n);
  const std::size_t ncolumns = h.columns.size();
  const std::string all_columns = fmt::format("the {} columns of ITEM: ATOMS", ncolumns);
  for (std::size_t i = 0; i < n; ++i) {
    std::string_view line;
    if (!lines.try_next_line(line))  // the frame scan has counted the lines; kept for safety
      lines.fail_at(lines.line_number() + 1,
                    fmt::format("expected atom line {} of {}, found end of file", i + 1, n));
    if (line.starts_with("ITEM:"))
      lines.fail(
          fmt::format("expected {} atom lines after ITEM: ATOMS at line {}, found {} before '{}'",
                      n, h.atoms_line, i, line));
    FieldCursor f = lines.fields(line);
    for (std::size_t c = 0; c < ncolumns; ++c) {
      const Column column = h.columns[c];
      const std::string& what = h.what[c];
      switch (column) {
        case Column::skip:
          f.next_token(what);
          break;
        case Column::id:
          p.id[i] = f.next_int64(what);
          break;
        case Column::type:
          p.type[i] = f.next_int(what);
          break;
        case Column::radius:
          p.radius[i] = f.next_double(what);
          break;
        case Column::diameter:
          p.radius[i] = 0.5 * f.next_double(what);
          break;
        case Column::x:
        case Column::y:
        case Column::z:
        case Column::xs:
        case Column::ys:
        case Column::zs:
        case Column::xu:
        case Column::yu:
        case Column::zu:
        case Column::xsu:
        case Column::ysu:
        case Column::zsu:
          p.position[3 * i + (column - h.positions)] = f.next_double(what);
          break;
        case Column::ix:
        case Column::iy:
        case Column::iz:
          p.image[3 * i + (column - Column::ix)] = f.next_int(what);
          break;
        case Column::vx:
        case Column::vy:
        case Column::vz:
          p.velocity[3 * i + (column - Column::vx)] = f.next_double(what);
          break;
        case Column::omegax:
        case Column::omegay:
        case Column::omegaz:
          p.omega[3 * i + (column - Column::omegax)] = f.next_double(what);
          break;
      }
    }
    f.expect_end(all_columns);
  }
  if (h.positions == Column::xs || h.positions == Column::xsu)  // r = origin + H s
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d r =
          s.box.to_cartesian(Eigen::Map<const Eigen::Vector3d>(&p.position[3 * i]));
      Eigen::Map<Eigen::Vector3d>(&p.position[3 * i]) = r;
    }
  return s;
}

}  // namespace

Snapshot read_lammps_dump(const std::string& path, const ReadOptions& options) {
  const TextFile file(path);
  LineCursor lines(file.text(), path);
  FrameHeader header;
  const auto frames = frame_starts(lines, options.frame, [&](LineCursor& l, std::size_t k) {
    if (!read_frame_header(l, header, k > 0)) return false;
    const auto n = static_cast<std::size_t>(header.atoms);
    const std::size_t present = l.skip_lines(n);
    if (present < n)
      l.fail_at(
          l.line_number() + 1,
          fmt::format("expected atom line {} of {} (ITEM: ATOMS at line {}), found end of file",
                      present + 1, n, header.atoms_line));
    return true;
  });
  if (frames.empty())
    throw InputError(fmt::format("{}: no frame found, expected ITEM: TIMESTEP", path));
  const std::size_t index = frame_index(options.frame, frames.size(), path);
  lines.seek(frames[index]);
  read_frame_header(lines, header, index > 0);
  Snapshot s = read_atoms(lines, header);
  if (options.frame < 0) s.frames_in_file = frames.size();  // the scan went to the end
  return s;
}

void write_lammps_dump(TextFileWriter& out, const Snapshot& snapshot) {
  const Box& box = snapshot.box;
  const Particles& p = snapshot.particles;
  if (snapshot.time != 0) out.print("ITEM: TIME\n{}\n", snapshot.time);
  out.print("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", snapshot.step, p.size());
  std::string flags;
  for (bool periodic : snapshot.periodic) flags += periodic ? " pp" : " ff";
  if (box.is_orthogonal()) {
    const std::array<double, 6> b = lammps_bounds(box);
    out.print("ITEM: BOX BOUNDS{}\n{} {}\n{} {}\n{} {}\n", flags, b[0], b[1], b[2], b[3], b[4],
              b[5]);
  } else {
    const std::array<double, 6> b = dump_bounding_bounds(box);
    out.print("ITEM: BOX BOUNDS xy xz yz{}\n{} {} {}\n{} {} {}\n{} {} {}\n", flags, b[0], b[1],
              box.xy(), b[2], b[3], box.xz(), b[4], b[5], box.yz());
  }
  out.print("ITEM: ATOMS id type{} x y z{}{}{}\n", p.has_radius() ? " radius" : "",
            p.has_image() ? " ix iy iz" : "", p.has_velocity() ? " vx vy vz" : "",
            p.has_omega() ? " omegax omegay omegaz" : "");
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.print("{} {}", p.id[i], p.type[i]);
    if (p.has_radius()) out.print(" {}", p.radius[i]);
    out.print(" {} {} {}", p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    if (p.has_image())
      out.print(" {} {} {}", p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    if (p.has_velocity())
      out.print(" {} {} {}", p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    if (p.has_omega())
      out.print(" {} {} {}", p.omega[3 * i], p.omega[3 * i + 1], p.omega[3 * i + 2]);
    out.write("\n");
  }
}

}  // namespace jampack::io
