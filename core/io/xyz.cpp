#include "core/io/xyz.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/errors.hpp"
#include "core/io/frames.hpp"
#include "core/io/text_reader.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

struct KeyValue {
  std::string key;         // lower case
  std::string value;       // unquoted, unescaped
  std::size_t column = 0;  // 0-based column of the value in the line
};

// key=value pairs of the comment line; a key without '=' is a flag and is kept with an empty value.
std::vector<KeyValue> parse_comment_line(std::string_view line, const LineCursor& lines) {
  std::vector<KeyValue> pairs;
  std::size_t i = 0;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (i < line.size()) {
    if (blank(line[i])) {
      ++i;
      continue;
    }
    const std::size_t key_start = i;
    while (i < line.size() && line[i] != '=' && !blank(line[i])) ++i;
    KeyValue kv;
    kv.key = to_lower(line.substr(key_start, i - key_start));
    if (i < line.size() && line[i] == '=') {
      ++i;
      kv.column = i;
      if (i < line.size() && line[i] == '"') {
        ++i;
        kv.column = i;
        while (i < line.size() && line[i] != '"') {
          if (line[i] == '\\' && i + 1 < line.size()) ++i;
          kv.value += line[i++];
        }
        if (i >= line.size())
          lines.fail(fmt::format("expected a closing '\"' for the value of {}", kv.key));
        ++i;
      } else {
        while (i < line.size() && !blank(line[i])) kv.value += line[i++];
      }
    }
    pairs.push_back(std::move(kv));
  }
  return pairs;
}

// A quoted value for the comment line.
std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

enum class Property {
  species,
  type,
  pos,
  radius,
  id,
  velo,
  omega,
  image,
  density,
  momenta,
  masses
};
struct PropertySpec {
  std::string_view name;
  Property property;
  std::string_view types;  // letters accepted (R real, I integer, S string)
  int count;
};
constexpr PropertySpec known_properties[] = {{"species", Property::species, "SI", 1},
                                             {"type", Property::type, "SI", 1},
                                             {"pos", Property::pos, "R", 3},
                                             {"radius", Property::radius, "R", 1},
                                             {"id", Property::id, "I", 1},
                                             {"velo", Property::velo, "R", 3},
                                             {"omega", Property::omega, "R", 3},
                                             {"image", Property::image, "I", 3},
                                             {"density", Property::density, "R", 1},
                                             {"momenta", Property::momenta, "R", 3},
                                             {"masses", Property::masses, "R", 1}};

struct Column {
  Property property;
  char letter;  // R, I or S as the file states it
};

std::vector<Column> parse_properties(const KeyValue& kv, const LineCursor& lines) {
  std::vector<std::string_view> parts;
  std::string_view rest = kv.value;
  for (std::size_t colon; (colon = rest.find(':')) != std::string_view::npos;
       rest.remove_prefix(colon + 1))
    parts.push_back(rest.substr(0, colon));
  parts.push_back(rest);
  if (parts.size() % 3 != 0)
    lines.fail(fmt::format("expected Properties as name:type:count triples, found '{}'", kv.value));
  std::vector<Column> columns;
  const auto has = [&](Property q) {
    return std::any_of(columns.begin(), columns.end(),
                       [&](const Column& c) { return c.property == q; });
  };
  for (std::size_t k = 0; k < parts.size(); k += 3) {
    const std::string name = to_lower(parts[k]);
    const auto spec = std::find_if(std::begin(known_properties), std::end(known_properties),
                                   [&](const PropertySpec& s) { return s.name == name; });
    if (spec == std::end(known_properties))
      lines.fail(
          fmt::format("unknown property '{}' in Properties; jampack reads species, type, pos, "
                      "radius, id, velo, omega, image, density, momenta and masses",
                      parts[k]));
    const std::string triple = fmt::format("{}:{}:{}", parts[k], parts[k + 1], parts[k + 2]);
    if (parts[k + 1].size() != 1 || spec->types.find(parts[k + 1][0]) == std::string_view::npos ||
        parts[k + 2] != std::to_string(spec->count))
      lines.fail(fmt::format("expected property {} with type {} and {} column{}, found '{}'",
                             spec->name, spec->types, spec->count, spec->count == 1 ? "" : "s",
                             triple));
    Column column{spec->property, parts[k + 1][0]};
    // type:S:1 is a species column under another name (jampack read it so before type:I:1).
    if (column.property == Property::type && column.letter == 'S')
      column.property = Property::species;
    if (has(column.property))
      lines.fail(fmt::format(
          "property '{}' appears twice in Properties{}", parts[k],
          column.property == Property::species ? " (type:S:1 is read as species)" : ""));
    columns.push_back(column);
  }
  if (!has(Property::pos)) lines.fail("expected pos:R:3 in Properties");
  if (has(Property::velo) && has(Property::momenta))
    lines.fail("expected one of velo:R:3 and momenta:R:3 in Properties, found both");
  if (has(Property::density) && has(Property::masses))
    lines.fail("expected one of density:R:1 and masses:R:1 in Properties, found both");
  return columns;
}

bool parse_bool(std::string_view token, const LineCursor& lines) {
  const std::string t = to_lower(token);
  if (t == "t" || t == "true" || t == "1") return true;
  if (t == "f" || t == "false" || t == "0") return false;
  lines.fail(fmt::format("expected T or F in pbc, found '{}'", token));
}

std::string matrix_text(const Eigen::Matrix3d& m) {
  return fmt::format("[[{} {} {}] [{} {} {}] [{} {} {}]]", m(0, 0), m(0, 1), m(0, 2), m(1, 0),
                     m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2));
}

// The box of a Lattice, rotated into LAMMPS form when it is not in it (see xyz.hpp).
Box lattice_box(const Eigen::Vector3d& origin, const Eigen::Matrix3d& H, const std::string& lattice,
                const LineCursor& lines, XyzReadInfo& info) {
  const std::string where = fmt::format("{} (Lattice)", lines.where());
  info.origin = origin;
  info.lattice = H;
  const bool lammps_form =
      H(1, 0) == 0 && H(2, 0) == 0 && H(2, 1) == 0 && H(0, 0) > 0 && H(1, 1) > 0 && H(2, 2) > 0;
  if (lammps_form || !H.allFinite()) return Box::from_matrix(origin, H, where);
  const Eigen::Vector3d a = H.col(0), b = H.col(1), c = H.col(2);
  const double volume = a.cross(b).dot(c);
  const double la = a.norm();
  const Eigen::Vector3d e1 = a / la;
  const Eigen::Vector3d b_normal = b - b.dot(e1) * e1;
  const double ly = b_normal.norm();
  if (!(la > 0) || !(ly > 0) || volume == 0)
    throw InputError(fmt::format(
        "{}: Lattice=\"{}\" is flat (a, b, c span no volume); expected three edge vectors of a "
        "cell",
        where, lattice));
  if (volume < 0)
    throw InputError(fmt::format(
        "{}: Lattice=\"{}\" is left-handed ((a x b) . c = {} < 0); LAMMPS form is right-handed "
        "and no rotation turns one into the other: list the edges as b a c (the same cell, "
        "right-handed; positions stay, image flag columns swap with the edges)",
        where, lattice, volume));
  const Eigen::Vector3d e2 = b_normal / ly;
  const Eigen::Vector3d e3 = e1.cross(e2);
  Eigen::Matrix3d R;
  R.row(0) = e1.transpose();
  R.row(1) = e2.transpose();
  R.row(2) = e3.transpose();
  Eigen::Matrix3d L;
  L << la, b.dot(e1), c.dot(e1), 0, ly, c.dot(e2), 0, 0, c.dot(e3);
  info.rotated = true;
  info.rotation = R;
  return Box::from_matrix(origin, L, where);
}

// The comment line: box, step, time, periodicity and the column layout.
std::vector<Column> read_comment_line(std::string_view line, const LineCursor& lines, Snapshot& s,
                                      XyzReadInfo& info) {
  bool have_lattice = false, have_properties = false;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H;
  std::string lattice;
  std::vector<Column> columns;
  for (const KeyValue& kv : parse_comment_line(line, lines)) {
    FieldCursor f(kv.value, lines, kv.column);
    if (kv.key == "lattice") {
      for (int edge = 0; edge < 3; ++edge)
        for (int k = 0; k < 3; ++k) H(k, edge) = f.next_double("9 numbers in Lattice");
      f.expect_end("the 9 numbers of Lattice");
      lattice = kv.value;
      have_lattice = true;
    } else if (kv.key == "origin") {
      for (int k = 0; k < 3; ++k) origin(k) = f.next_double("3 numbers in Origin");
      f.expect_end("the 3 numbers of Origin");
    } else if (kv.key == "properties") {
      columns = parse_properties(kv, lines);
      have_properties = true;
    } else if (kv.key == "time") {
      s.time = f.next_double("a number for Time");
      f.expect_end("Time");
    } else if (kv.key == "timestep") {
      s.step = f.next_int64("an integer for Timestep");
      f.expect_end("Timestep");
    } else if (kv.key == "pbc") {
      for (int k = 0; k < 3; ++k)
        s.periodic[k] = parse_bool(f.next_token("3 flags T/F in pbc"), lines);
      f.expect_end("the 3 flags of pbc");
    }
  }
  if (!have_lattice)
    lines.fail("expected Lattice=\"ax ay az bx by bz cx cy cz\" on the comment line");
  if (!have_properties)
    lines.fail("expected Properties=species:S:1:pos:R:3:... on the comment line");
  s.box = lattice_box(origin, H, lattice, lines, info);
  return columns;
}

// Species to types: symbols numbered in the order of first appearance, or integers as they are.
class SpeciesTypes {
 public:
  SpeciesTypes(XyzReadInfo& info, bool integers_only)
      : info_(info), integers_only_(integers_only) {}
  // The type of a particle whose species is `token` (field cursor `f` for messages).
  int type_of(std::string_view token, FieldCursor& f, const LineCursor& lines) {
    note_symbol(token);
    std::int64_t number = 0;
    const bool integer = parse_int64(token, number);
    if (kind_ == Kind::unknown) {
      kind_ = integer || integers_only_ ? Kind::integer : Kind::symbol;
      first_line_ = lines.line_number();
    }
    if (kind_ == Kind::integer) {
      if (!integer || number < std::numeric_limits<int>::min() ||
          number > std::numeric_limits<int>::max())
        f.fail_expected(
            integers_only_
                ? "an integer species (Properties says species:I:1)"
                : fmt::format("an integer species (the LAMMPS atom type), as on line {}; a file "
                              "gives either symbols or integers",
                              first_line_),
            token);
      return static_cast<int>(number);
    }
    if (integer)
      f.fail_expected(fmt::format("a species symbol or name, as on line {}; a file gives either "
                                  "symbols or integers",
                                  first_line_),
                      token);
    return symbol_type(token);
  }
  // Records the species of a particle whose type came from the type column.
  void record(std::string_view token, int type) {
    note_symbol(token);
    if (type < 1 || type > 1'000'000) return;  // no table for odd types
    if (info_.type_symbols.size() < static_cast<std::size_t>(type))
      info_.type_symbols.resize(static_cast<std::size_t>(type));
    std::string& s = info_.type_symbols[static_cast<std::size_t>(type) - 1];
    if (s.empty()) s = token;
  }
  // Species were read and every one is X (ASE's dummy element, whose mass ASE takes as 1).
  bool all_x() const { return seen_ && all_x_; }

 private:
  enum class Kind { unknown, integer, symbol };
  void note_symbol(std::string_view token) {
    seen_ = true;
    all_x_ = all_x_ && token == "X";
  }
  int symbol_type(std::string_view token) {
    if (token == last_symbol_) return last_type_;
    auto it = symbols_.find(token);
    if (it == symbols_.end()) {
      it = symbols_.emplace(std::string(token), static_cast<int>(symbols_.size()) + 1).first;
      info_.type_symbols.emplace_back(token);
    }
    last_symbol_ = it->first;
    last_type_ = it->second;
    return last_type_;
  }
  XyzReadInfo& info_;
  bool integers_only_;
  Kind kind_ = Kind::unknown;
  long first_line_ = 0;
  std::map<std::string, int, std::less<>> symbols_;
  std::string_view last_symbol_;  // points into symbols_ (stable node storage)
  int last_type_ = 0;
  bool seen_ = false, all_x_ = true;
};

void read_particles(LineCursor& lines, std::size_t n, const std::vector<Column>& columns,
                    Particles& p, XyzReadInfo& info) {
  p.resize(n);
  const auto has = [&](Property q) {
    return std::any_of(columns.begin(), columns.end(),
                       [&](const Column& c) { return c.property == q; });
  };
  const bool species_integers = std::any_of(columns.begin(), columns.end(), [](const Column& c) {
    return c.property == Property::species && c.letter == 'I';
  });
  const bool type_column = has(Property::type);
  if (has(Property::radius)) resize_large(p.radius, n);
  if (has(Property::velo) || has(Property::momenta)) resize_large(p.velocity, 3 * n);
  if (has(Property::omega)) resize_large(p.omega, 3 * n);
  if (has(Property::image)) resize_large(p.image, 3 * n);
  if (has(Property::density)) resize_large(p.density, n);
  std::vector<double> masses;
  if (has(Property::masses)) resize_large(masses, n);
  SpeciesTypes species(info, species_integers);
  for (std::size_t i = 0; i < n; ++i) {
    FieldCursor f = lines.fields(lines.next_line("a particle line"));
    std::string_view species_token;
    for (const Column& c : columns) {
      switch (c.property) {
        case Property::species: {
          species_token = f.next_token("a species (a chemical symbol, a type name or an integer)");
          if (!type_column) p.type[i] = species.type_of(species_token, f, lines);
          break;
        }
        case Property::type:
          p.type[i] = f.next_int("an integer type (the LAMMPS atom type)");
          break;
        case Property::pos:
          f.next_doubles(&p.position[3 * i], 3, "a coordinate of pos");
          break;
        case Property::radius:
          p.radius[i] = f.next_double("a radius");
          break;
        case Property::id:
          p.id[i] = f.next_int64("an integer id");
          break;
        case Property::velo:
          f.next_doubles(&p.velocity[3 * i], 3, "a component of velo");
          break;
        case Property::momenta:
          f.next_doubles(&p.velocity[3 * i], 3, "a component of momenta");
          break;
        case Property::omega:
          f.next_doubles(&p.omega[3 * i], 3, "a component of omega");
          break;
        case Property::image:
          f.next_ints(&p.image[3 * i], 3, "an integer image flag");
          break;
        case Property::density:
          p.density[i] = f.next_double("a density");
          break;
        case Property::masses:
          masses[i] = f.next_double("a mass");
          if (!(masses[i] > 0))
            lines.fail(fmt::format("expected a positive mass, found {}", masses[i]));
          break;
      }
    }
    f.expect_end("the columns named in Properties");
    if (type_column && !species_token.empty()) species.record(species_token, p.type[i]);
  }
  if (has(Property::momenta)) {
    if (masses.empty() && !species.all_x())
      throw InputError(fmt::format(
          "{}: momenta:R:3 without masses:R:1: the velocities are momenta / mass, and jampack "
          "knows ASE's default mass only for species X (1); write the masses (atoms.set_masses() "
          "before ase.io.write) or the velocities as velo:R:3",
          lines.path()));
    if (!masses.empty())
      for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) p.velocity[3 * i + k] /= masses[i];
  }
  if (!masses.empty() && p.has_radius()) {
    resize_large(p.density, n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = p.radius[i];
      p.density[i] = masses[i] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
  }
}

// Turns positions, velocities and angular velocities as the Lattice was turned.
void rotate_particles(const XyzReadInfo& info, Particles& p) {
  const Eigen::Matrix3d& R = info.rotation;
  const Eigen::Vector3d& o = info.origin;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Eigen::Map<Eigen::Vector3d> r(&p.position[3 * i]);
    const Eigen::Vector3d turned = o + R * (Eigen::Vector3d(r) - o);
    r = turned;
    if (p.has_velocity()) {
      Eigen::Map<Eigen::Vector3d> v(&p.velocity[3 * i]);
      v = R * Eigen::Vector3d(v);
    }
    if (p.has_omega()) {
      Eigen::Map<Eigen::Vector3d> w(&p.omega[3 * i]);
      w = R * Eigen::Vector3d(w);
    }
  }
}

// The particle count line of a frame; false at the end of the text (blank lines aside).
bool read_count_line(LineCursor& lines, std::int64_t& n) {
  std::string_view line;
  do {
    if (!lines.try_next_line(line)) return false;
  } while (trim(line).empty());
  FieldCursor f = lines.fields(line);
  n = f.next_int64("the number of particles (an integer) on the first line of a frame");
  f.expect_end("the number of particles");
  if (n < 0) lines.fail(fmt::format("expected a number of particles >= 0, found {}", n));
  return true;
}

}  // namespace

std::vector<std::string> XyzReadInfo::notes() const {
  std::vector<std::string> lines;
  if (rotated) {
    lines.push_back(fmt::format("xyz_lattice = {}", matrix_text(lattice)));
    lines.push_back(fmt::format(
        "xyz_rotation = {} (the Lattice turned into LAMMPS form: r' = origin + R (r - origin), "
        "origin {} {} {})",
        matrix_text(rotation), origin(0), origin(1), origin(2)));
  }
  // jampack's own files name every type X: nothing to tell.
  if (std::all_of(type_symbols.begin(), type_symbols.end(),
                  [](const std::string& s) { return s.empty() || s == "X"; }))
    return lines;
  std::string types;
  for (std::size_t t = 0; t < type_symbols.size(); ++t)
    if (!type_symbols[t].empty())
      types += fmt::format("{}{} = {}", types.empty() ? "" : ", ", t + 1, type_symbols[t]);
  if (!types.empty()) lines.push_back(fmt::format("xyz_species_types = {}", types));
  return lines;
}

Snapshot read_xyz(const std::string& path, const ReadOptions& options, XyzReadInfo* info_out) {
  const TextFile file(path);
  LineCursor lines(file.text(), path);
  const auto frames = frame_starts(lines, options.frame, [](LineCursor& l, std::size_t) {
    std::int64_t n = 0;
    if (!read_count_line(l, n)) return false;
    const long count_line = l.line_number();
    const auto want = static_cast<std::size_t>(n) + 1;  // the comment line and n particles
    const std::size_t present = l.skip_lines(want);
    if (present < want)
      l.fail_at(l.line_number() + 1,
                fmt::format("expected {} particle lines after the comment line (frame at line "
                            "{}), found end of file after {}",
                            n, count_line, present == 0 ? 0 : present - 1));
    return true;
  });
  if (frames.empty())
    throw InputError(fmt::format("{}: no frame found, expected a particle count", path));
  lines.seek(frames[frame_index(options.frame, frames.size(), path)]);
  std::int64_t n = 0;
  read_count_line(lines, n);
  Snapshot s;
  XyzReadInfo info;
  const std::vector<Column> columns =
      read_comment_line(lines.next_line("the comment line"), lines, s, info);
  read_particles(lines, static_cast<std::size_t>(n), columns, s.particles, info);
  if (info.rotated) rotate_particles(info, s.particles);
  if (info_out) *info_out = std::move(info);
  if (options.frame < 0) s.frames_in_file = frames.size();  // the scan went to the end
  return s;
}

void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance) {
  write_xyz(out, snapshot, provenance, {});
}

void write_xyz(TextFileWriter& out, const Snapshot& snapshot, const Provenance& provenance,
               const std::vector<XyzColumn>& extra) {
  const Particles& p = snapshot.particles;
  for (const XyzColumn& c : extra)
    if (c.values.size() != p.size())
      throw std::logic_error(fmt::format("write_xyz: column {} has {} values for {} particles", c.name,
                                         c.values.size(), p.size()));
  const Eigen::Matrix3d& H = snapshot.box.matrix();
  const Eigen::Vector3d& o = snapshot.box.origin();
  std::string properties = "species:S:1:pos:R:3";
  if (p.has_radius()) properties += ":radius:R:1";
  properties += ":id:I:1:type:I:1";
  if (p.has_velocity()) properties += ":velo:R:3";
  if (p.has_omega()) properties += ":omega:R:3";
  if (p.has_image()) properties += ":image:I:3";
  if (p.has_density()) properties += ":density:R:1";
  for (const XyzColumn& c : extra) properties += fmt::format(":{}:{}:1", c.name, c.integer ? 'I' : 'R');
  const auto flag = [](bool b) { return b ? 'T' : 'F'; };
  out.print(
      "{}\nLattice=\"{} {} {} {} {} {} {} {} {}\" Origin=\"{} {} {}\" Properties={} Time={} "
      "Timestep={} pbc=\"{} {} {}\"",
      p.size(), H(0, 0), H(1, 0), H(2, 0), H(0, 1), H(1, 1), H(2, 1), H(0, 2), H(1, 2), H(2, 2),
      o(0), o(1), o(2), properties, snapshot.time, snapshot.step, flag(snapshot.periodic[0]),
      flag(snapshot.periodic[1]), flag(snapshot.periodic[2]));
  out.print(" jampack_version={} jampack_command={}", quoted(provenance.version),
            quoted(provenance.command_line));
  if (!provenance.input_path.empty())
    out.print(" jampack_input={} jampack_input_checksum={}", quoted(provenance.input_path),
              quoted(provenance.input_checksum));
  out.write("\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    // X: ASE's dummy element (ASE takes species as chemical symbols); the type is its own column.
    out.print("X {} {} {}", p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    if (p.has_radius()) out.print(" {}", p.radius[i]);
    out.print(" {} {}", p.id[i], p.type[i]);
    if (p.has_velocity())
      out.print(" {} {} {}", p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    if (p.has_omega())
      out.print(" {} {} {}", p.omega[3 * i], p.omega[3 * i + 1], p.omega[3 * i + 2]);
    if (p.has_image())
      out.print(" {} {} {}", p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    if (p.has_density()) out.print(" {}", p.density[i]);
    for (const XyzColumn& c : extra) {
      if (c.integer)
        out.print(" {}", static_cast<long long>(c.values[i]));
      else
        out.print(" {}", c.values[i]);
    }
    out.write("\n");
  }
}

}  // namespace jampack::io
