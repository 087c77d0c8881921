#include "core/io/lammps_data.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fmt/format.h>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "core/errors.hpp"
#include "core/io/lammps_box.hpp"
#include "core/io/text_reader.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

// The text of a line before '#', trimmed; the comment after '#' goes to `comment` if given.
std::string_view strip_comment(std::string_view line, std::string_view* comment = nullptr) {
  const std::size_t hash = line.find('#');
  if (comment) *comment = hash == std::string_view::npos ? "" : trim(line.substr(hash + 1));
  return trim(line.substr(0, hash));
}

// The next line with text before its comment, trimmed; false at the end of the file.
bool next_content_line(LineCursor& lines, std::string_view& content, std::string_view& comment) {
  std::string_view line;
  while (lines.try_next_line(line)) {
    content = strip_comment(line, &comment);
    if (!content.empty()) return true;
  }
  return false;
}

// The section keywords of LAMMPS read_data (2022-01-06). Header and section lines start with a
// number (or a sign); a line that starts with a letter is a section keyword only if it is one of
// these: anything else ("nan 4.4 xlo xhi", a typo such as "Velocites") is an error, as in LAMMPS,
// not the silent end of the header or a section to skip.
constexpr std::string_view section_keywords[] = {
    "Atoms",           "Velocities",        "Masses",          "Ellipsoids",
    "Lines",           "Triangles",         "Bodies",          "Bonds",
    "Angles",          "Dihedrals",         "Impropers",       "Pair Coeffs",
    "PairIJ Coeffs",   "Bond Coeffs",       "Angle Coeffs",    "Dihedral Coeffs",
    "Improper Coeffs", "BondBond Coeffs",   "BondAngle Coeffs", "MiddleBondTorsion Coeffs",
    "EndBondTorsion Coeffs", "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs",
    "BondBond13 Coeffs", "AngleAngle Coeffs"};

bool is_section_keyword(std::string_view content) {
  return std::find(std::begin(section_keywords), std::end(section_keywords), content) !=
         std::end(section_keywords);
}

// A line that starts with a letter but is no section keyword.
bool looks_like_a_keyword(std::string_view content) {
  return !content.empty() && std::isalpha(static_cast<unsigned char>(content[0])) &&
         !is_section_keyword(content) && to_lower(content.substr(0, 3)) != "nan" &&
         to_lower(content.substr(0, 3)) != "inf";
}

[[noreturn]] void fail_unknown_section(const LineCursor& lines, std::string_view content) {
  std::string known;
  for (const auto k : section_keywords) known += fmt::format("{}'{}'", known.empty() ? "" : ", ", k);
  lines.fail(fmt::format("unknown section keyword '{}'; expected a header line or one of {} "
                         "(LAMMPS read_data)",
                         content, known));
}

// Bytes an Atoms line of atom_style sphere takes at least: 7 one-character fields, 6 blanks and
// the end of line.
constexpr std::size_t min_atom_line_bytes = 14;
// Bytes jampack holds per atom while it reads a data file (the arrays of Particles, and the
// Velocities section before it is matched to the atoms).
constexpr double bytes_per_atom_read = 200;

// The value after "key = " in a title such as LAMMPS write_data's
// "LAMMPS data file via write_data, version 29 Sep 2021, timestep = 834000".
std::string_view title_value(std::string_view title, std::string_view key) {
  const std::string needle = fmt::format("{} = ", key);
  for (std::size_t at = title.find(needle); at != std::string_view::npos;
       at = title.find(needle, at + 1)) {
    if (at > 0 && (std::isalnum(static_cast<unsigned char>(title[at - 1])) || title[at - 1] == '_'))
      continue;
    std::string_view value = title.substr(at + needle.size());
    return value.substr(0, value.find_first_of(" ,\t"));
  }
  return {};
}

std::vector<std::string_view> split(std::string_view content, const LineCursor& lines) {
  FieldCursor f = lines.fields(content);
  std::vector<std::string_view> tokens;
  while (!f.at_end()) tokens.push_back(f.next_token(""));
  return tokens;
}

struct Header {
  std::int64_t atoms = 0;  // LAMMPS defaults: no atoms, box -0.5..0.5 (read_data doc)
  int types = -1;
  std::array<double, 6> bounds{-0.5, 0.5, -0.5, 0.5, -0.5, 0.5};
  std::array<double, 3> tilt{0, 0, 0};
  bool tilt_line = false;  // the file declared a triclinic box (even with zero tilts)
  std::string box_where;  // lines of the box, for messages
  long atoms_line = 0;    // the line of "N atoms"
};

// One header line; false if it is not a header line LAMMPS would accept.
bool read_header_line(std::string_view content, const LineCursor& lines, Header& h) {
  const std::vector<std::string_view> t = split(content, lines);
  const auto tail_is = [&](std::initializer_list<std::string_view> words) {
    return t.size() >= words.size() &&
           std::equal(words.begin(), words.end(), t.end() - static_cast<long>(words.size()));
  };
  FieldCursor f = lines.fields(content);
  const char* axes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    const std::string lo = fmt::format("{}lo", axes[axis]), hi = fmt::format("{}hi", axes[axis]);
    if (t.size() == 4 && tail_is({lo, hi})) {
      h.bounds[2 * axis] = f.next_double(fmt::format("{} (a number)", lo));
      h.bounds[2 * axis + 1] = f.next_double(fmt::format("{} (a number)", hi));
      h.box_where +=
          fmt::format("{}{}", h.box_where.empty() ? "lines " : ", ", lines.line_number());
      return true;
    }
  }
  if (t.size() == 6 && tail_is({"xy", "xz", "yz"})) {
    for (double& tilt : h.tilt) tilt = f.next_double("a tilt factor xy, xz or yz (a number)");
    h.tilt_line = true;
    h.box_where += fmt::format("{}{}", h.box_where.empty() ? "lines " : ", ", lines.line_number());
    return true;
  }
  if (t.size() == 2 && t[1] == "atoms") {
    h.atoms = f.next_int64("the number of atoms (an integer)");
    if (h.atoms < 0) lines.fail(fmt::format("expected a number of atoms >= 0, found {}", h.atoms));
    // The count is a claim: checked against memory and against what the file can hold before
    // anything is allocated for it.
    check_memory(static_cast<double>(h.atoms) * bytes_per_atom_read,
                 fmt::format("{}:{}: the header's {} atoms", lines.path(), lines.line_number(), h.atoms));
    h.atoms_line = lines.line_number();
    return true;
  }
  if (t.size() == 3 && tail_is({"atom", "types"})) {
    h.types = f.next_int("the number of atom types (an integer)");
    return true;
  }
  // Counts that atom_style sphere does not use (read_data doc, header keywords): skipped.
  constexpr std::string_view topology[] = {"bonds",      "angles", "dihedrals", "impropers",
                                           "ellipsoids", "lines",  "triangles", "bodies"};
  if (t.size() == 2 &&
      std::find(std::begin(topology), std::end(topology), t[1]) != std::end(topology))
    return true;
  if (t.size() == 3 && t[2] == "types") return true;                        // bond types, ...
  if (t.size() >= 4 && t[1] == "extra" && t.back() == "atom") return true;  // extra ... per atom
  return false;
}

struct Velocities {
  std::vector<std::int64_t> id;
  std::vector<long> line;
  std::vector<double> velocity, omega;
};

// Reads `n` data lines of a section, skipping blank and comment lines; `parse` gets each line.
template <typename Parse>
void read_section_lines(LineCursor& lines, std::size_t n, std::string_view section, Parse parse) {
  const long keyword_line = lines.line_number();
  std::string_view content, comment;
  for (std::size_t i = 0; i < n; ++i) {
    if (!next_content_line(lines, content, comment))
      lines.fail_at(
          lines.line_number() + 1,
          fmt::format("expected {} lines in the {} section (line {}), found {} before the "
                      "end of the file",
                      n, section, keyword_line, i));
    if (is_section_keyword(content))
      lines.fail(fmt::format("expected {} lines in the {} section (line {}), found {} before '{}'",
                             n, section, keyword_line, i, content));
    parse(content, i);
  }
}

void read_atoms(LineCursor& lines, const Header& h, Particles& p) {
  const auto n = static_cast<std::size_t>(h.atoms);
  // The header's count is a claim: what is left of the file must be able to hold it before the
  // arrays are allocated.
  if (static_cast<double>(n) * min_atom_line_bytes - 1 > static_cast<double>(lines.bytes_left()))
    lines.fail(fmt::format("the header declares {} atoms (line {}), but the {} bytes left in the "
                           "file hold at most {} Atoms lines ({} bytes or more each)",
                           h.atoms, h.atoms_line, lines.bytes_left(),
                           lines.bytes_left() / min_atom_line_bytes, min_atom_line_bytes));
  p.resize(n);
  resize_large(p.radius, n);
  resize_large(p.density, n);
  bool image = false;
  read_section_lines(lines, n, "Atoms", [&](std::string_view content, std::size_t i) {
    if (i == 0) {
      const std::size_t fields = split(content, lines).size();
      if (fields != 7 && fields != 10)
        lines.fail(
            fmt::format("expected 7 or 10 fields for atom_style sphere (id type diameter "
                        "density x y z [ix iy iz]), found {}",
                        fields));
      image = fields == 10;
      if (image) resize_large(p.image, 3 * n);
    }
    FieldCursor f = lines.fields(content);
    p.id[i] = f.next_int64("an atom id (an integer)");
    p.type[i] = f.next_int("an atom type (an integer)");
    if (p.type[i] < 1 || (h.types >= 0 && p.type[i] > h.types))
      lines.fail(h.types >= 0 ? fmt::format("atom type {} is outside 1..{} (the header's atom "
                                            "types)",
                                            p.type[i], h.types)
                              : fmt::format("atom type {} must be >= 1", p.type[i]));
    p.radius[i] = 0.5 * f.next_double("a diameter (a number)");
    p.density[i] = f.next_double("a density (a number)");
    f.next_doubles(&p.position[3 * i], 3, "a coordinate (a number)");
    if (image) f.next_ints(&p.image[3 * i], 3, "an image flag (an integer)");
    f.expect_end(image ? "id type diameter density x y z ix iy iz"
                       : "id type diameter density x y z (as on the first Atoms line)");
  });
}

void read_velocities(LineCursor& lines, std::size_t n, Velocities& v) {
  resize_large(v.id, n);
  resize_large(v.line, n);
  resize_large(v.velocity, 3 * n);
  resize_large(v.omega, 3 * n);
  read_section_lines(lines, n, "Velocities", [&](std::string_view content, std::size_t i) {
    FieldCursor f = lines.fields(content);
    v.id[i] = f.next_int64("an atom id (an integer)");
    v.line[i] = lines.line_number();
    f.next_doubles(&v.velocity[3 * i], 3, "a velocity (a number)");
    f.next_doubles(&v.omega[3 * i], 3, "an angular velocity (a number)");
    f.expect_end("id vx vy vz wx wy wz (atom_style sphere)");
  });
}

// Gives each atom the Velocities line with its id.
void match_velocities(const LineCursor& lines, Velocities& v, Particles& p) {
  if (v.id == p.id) {  // the usual case: same order as Atoms (LAMMPS write_data)
    p.velocity = std::move(v.velocity);
    p.omega = std::move(v.omega);
    return;
  }
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!index.emplace(p.id[i], i).second)
      throw InputError(
          fmt::format("{}: atom id {} appears twice in the Atoms section", lines.path(), p.id[i]));
  p.velocity.assign(3 * p.size(), 0.0);
  p.omega.assign(3 * p.size(), 0.0);
  std::vector<bool> done(p.size(), false);
  for (std::size_t k = 0; k < v.id.size(); ++k) {
    const auto it = index.find(v.id[k]);
    if (it == index.end() || done[it->second])
      lines.fail_at(v.line[k], fmt::format("Velocities line for atom id {}, which {}", v.id[k],
                                           it == index.end() ? "is not in the Atoms section"
                                                             : "already has a Velocities line"));
    done[it->second] = true;
    for (int c = 0; c < 3; ++c) {
      p.velocity[3 * it->second + c] = v.velocity[3 * k + c];
      p.omega[3 * it->second + c] = v.omega[3 * k + c];
    }
  }
}

}  // namespace

Snapshot read_lammps_data(const std::string& path) {
  const TextFile file(path);
  LineCursor lines(file.text(), path);
  Snapshot s;
  const std::string_view title = lines.next_line("a title line");
  if (const std::string_view step = title_value(title, "timestep"); !step.empty())
    parse_int64(step, s.step);
  if (const std::string_view time = title_value(title, "time"); !time.empty())
    parse_double(time, s.time);

  Header h;
  std::string_view content, comment;
  bool have_section;  // the line in `content` is a section keyword
  while ((have_section = next_content_line(lines, content, comment)) &&
         !is_section_keyword(content)) {
    if (looks_like_a_keyword(content)) fail_unknown_section(lines, content);
    if (!read_header_line(content, lines, h))
      lines.fail(
          fmt::format("unrecognised header line '{}'; expected 'N atoms', 'N atom types', "
                      "'lo hi xlo xhi' (y, z alike) or 'xy xz yz xy xz yz'",
                      content));
  }
  if (h.atoms_line == 0 && h.box_where.empty() && !have_section)
    throw InputError(fmt::format("{}: holds only a title line ('{}') and no header: not a LAMMPS data file "
                                 "(expected 'N atoms', the box bounds and an Atoms section)",
                                 path, std::string(title.substr(0, 60))));
  s.box = Box::from_lammps(
      h.bounds[0], h.bounds[1], h.bounds[2], h.bounds[3], h.bounds[4], h.bounds[5], h.tilt[0],
      h.tilt[1], h.tilt[2],
      fmt::format("{}: {} (box header)", path, h.box_where.empty() ? "default box" : h.box_where));
  s.triclinic_box = h.tilt_line;
  bool have_atoms = false;
  Velocities velocities;
  bool have_velocities = false;
  while (have_section) {
    if (content == "Atoms") {
      if (have_atoms) lines.fail("a second Atoms section; expected one");
      if (!comment.empty() && comment != "sphere")
        lines.fail(fmt::format("Atoms section is for atom_style '{}', expected 'Atoms # sphere'",
                               comment));
      read_atoms(lines, h, s.particles);
      have_atoms = true;
    } else if (content == "Velocities") {
      if (have_velocities) lines.fail("a second Velocities section; expected one");
      read_velocities(lines, static_cast<std::size_t>(h.atoms), velocities);
      have_velocities = true;
    }
    // The next section keyword; lines of skipped sections are passed over.
    const bool skipping = content != "Atoms" && content != "Velocities";
    while ((have_section = next_content_line(lines, content, comment)) &&
           !is_section_keyword(content)) {
      if (looks_like_a_keyword(content)) fail_unknown_section(lines, content);
      if (!skipping)
        lines.fail(
            fmt::format("expected a section keyword after {} lines, found '{}' (more lines "
                        "than the header's {} atoms?)",
                        h.atoms, content, h.atoms));
    }
  }
  if (!have_atoms && h.atoms > 0)
    throw InputError(fmt::format("{}: the header declares {} atoms but there is no Atoms section",
                                 path, h.atoms));
  if (have_velocities) match_velocities(lines, velocities, s.particles);
  return s;
}

void write_lammps_data(TextFileWriter& out, const Snapshot& snapshot,
                       const Provenance& provenance) {
  const Particles& p = snapshot.particles;
  int types = 1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.type[i] < 1)
      throw InputError(fmt::format("{}: particle id {} has type {}; LAMMPS atom types are >= 1",
                                   out.name(), p.id[i], p.type[i]));
    types = std::max(types, p.type[i]);
  }
  out.print("LAMMPS data file via jampack {}, timestep = {}, time = {}\n", provenance.version,
            snapshot.step, snapshot.time);
  out.write(provenance.as_comment_lines());
  out.print("\n{} atoms\n{} atom types\n\n", p.size(), types);
  const std::array<double, 6> b = lammps_bounds(snapshot.box);
  out.print("{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n", b[0], b[1], b[2], b[3], b[4], b[5]);
  if (!snapshot.box.is_orthogonal() || snapshot.triclinic_box)
    out.print("{} {} {} xy xz yz\n", snapshot.box.xy(), snapshot.box.xz(), snapshot.box.yz());
  out.write("\nAtoms # sphere\n\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double radius = p.has_radius() ? p.radius[i] : 0.5;
    const double density =
        p.has_density() ? p.density[i] : 3.0 / (4.0 * std::numbers::pi * radius * radius * radius);
    out.print("{} {} {} {} {} {} {}", p.id[i], p.type[i], 2 * radius, density, p.position[3 * i],
              p.position[3 * i + 1], p.position[3 * i + 2]);
    if (p.has_image())
      out.print(" {} {} {}", p.image[3 * i], p.image[3 * i + 1], p.image[3 * i + 2]);
    out.write("\n");
  }
  if (p.has_velocity() || p.has_omega()) {
    out.write("\nVelocities\n\n");
    const auto value = [](const std::vector<double>& v, std::size_t k) {
      return v.empty() ? 0.0 : v[k];
    };
    for (std::size_t i = 0; i < p.size(); ++i)
      out.print("{} {} {} {} {} {} {}\n", p.id[i], value(p.velocity, 3 * i),
                value(p.velocity, 3 * i + 1), value(p.velocity, 3 * i + 2), value(p.omega, 3 * i),
                value(p.omega, 3 * i + 1), value(p.omega, 3 * i + 2));
  }
}

}  // namespace jampack::io
