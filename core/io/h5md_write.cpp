// Writing H5MD files (the layout: core/io/h5md.hpp): the whole file built in memory and written
// as one checked image.
#include <algorithm>
#include <cstdlib>
#include <fmt/format.h>
#include <hdf5.h>
#include <vector>

#include "core/errors.hpp"
#include "core/io/h5md.hpp"
#include "core/io/hdf5_handle.hpp"
#include "core/io/hdf5_image.hpp"

namespace jampack::io {
namespace {

using namespace hdf5;

constexpr hsize_t particles_per_chunk = 32768;

class Writer {
 public:
  Writer(hid_t file, std::string name) : file_(file), name_(std::move(name)) {}
  hid_t file() const { return file_; }

  template <typename Id>
  Id check(Id id, std::string_view object) const {
    if (id < 0)
      throw ResourceError(fmt::format("{}: {}: HDF5 could not write it (in memory)", name_, object));
    return id;
  }

  GroupHandle group(hid_t parent, const char* name, const std::string& path) const {
    PropertyHandle gcpl(check(H5Pcreate(H5P_GROUP_CREATE), path));
    check(H5Pset_obj_track_times(gcpl.get(), false), path);
    return GroupHandle(check(H5Gcreate2(parent, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), path));
  }

  void string_attribute(hid_t object, const char* name, const std::vector<std::string>& values,
                        bool scalar, const std::string& path) const {
    std::size_t width = 1;
    for (const auto& v : values) width = std::max(width, v.size());
    TypeHandle type(check(H5Tcopy(H5T_C_S1), path));
    check(H5Tset_size(type.get(), width), path);
    check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), path);
    const hsize_t count = values.size();
    SpaceHandle space(
        check(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), path));
    std::string buffer(width * values.size(), '\0');
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i].copy(buffer.data() + i * width, width);
    write_attribute(object, name, type.get(), type.get(), space.get(), buffer.data(), path);
  }

  void int_attribute(hid_t object, const char* name, const std::vector<int>& values, bool scalar,
                     const std::string& path) const {
    const hsize_t count = values.size();
    SpaceHandle space(
        check(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), path));
    write_attribute(object, name, H5T_STD_I32LE, H5T_NATIVE_INT, space.get(), values.data(), path);
  }

  // A chunked dataset whose first axis is unlimited (time; or the step list itself).
  void dataset(hid_t parent, const char* name, hid_t file_type, hid_t memory_type,
               const std::vector<hsize_t>& dims, const void* data, const std::string& path) const {
    std::vector<hsize_t> max_dims = dims, chunk = dims;
    max_dims[0] = H5S_UNLIMITED;
    chunk[0] = 1;
    if (dims.size() > 1) {  // the particle axis of particle elements: bounded chunks; may be empty
      chunk[1] = std::clamp<hsize_t>(dims[1], 1, particles_per_chunk);
      if (dims[1] == 0) max_dims[1] = H5S_UNLIMITED;
    }
    SpaceHandle space(
        check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()), path));
    PropertyHandle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), path));
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), path);
    check(H5Pset_obj_track_times(dcpl.get(), false), path);
    DatasetHandle d(check(
        H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
        path));
    hsize_t total = 1;
    for (hsize_t n : dims) total *= n;
    if (total > 0) check(H5Dwrite(d.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path);
  }

  // A time-dependent element with one sample: value [1][sample_dims...]; step and time are created
  // for position and hard-linked to position's for every other element.
  void element(hid_t parent, const char* name, const std::string& parent_path, hid_t file_type,
               hid_t memory_type, std::vector<hsize_t> sample_dims, const void* data,
               const Snapshot& s) const {
    const std::string path = parent_path + "/" + name;
    GroupHandle g = group(parent, name, path);
    sample_dims.insert(sample_dims.begin(), 1);
    dataset(g.get(), "value", file_type, memory_type, sample_dims, data, path + "/value");
    const std::string position = std::string(h5md_particles_group) + "/position";
    if (path == position) {
      dataset(g.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, {1}, &s.step, path + "/step");
      dataset(g.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {1}, &s.time, path + "/time");
    } else {
      for (const char* link : {"step", "time"})
        check(H5Lcreate_hard(file_, (position + "/" + link).c_str(), g.get(), link, H5P_DEFAULT,
                             H5P_DEFAULT),
              path + "/" + link);
    }
  }

 private:
  void write_attribute(hid_t object, const char* name, hid_t file_type, hid_t memory_type,
                       hid_t space, const void* data, const std::string& path) const {
    const std::string where = path + "@" + name;
    AttributeHandle a(
        check(H5Acreate2(object, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), where));
    check(H5Awrite(a.get(), memory_type, data), where);
  }

  hid_t file_;
  std::string name_;
};

std::string author_name() {
  for (const char* variable : {"USER", "LOGNAME"})
    if (const char* value = std::getenv(variable); value && *value) return value;
  return "unknown";
}

void plain_dataset(const Writer& w, hid_t parent, const char* name, hid_t file_type,
                   hid_t memory_type, const std::vector<hsize_t>& dims, const void* data) {
  const std::string path = std::string("/jampack/") + name;
  SpaceHandle space(w.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), path));
  PropertyHandle dcpl(w.check(H5Pcreate(H5P_DATASET_CREATE), path));
  w.check(H5Pset_obj_track_times(dcpl.get(), false), path);
  DatasetHandle d(w.check(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), path));
  w.check(H5Dwrite(d.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path);
}

void write_contact_history(const Writer& w, hid_t jampack_group,
                           const std::vector<ContactHistoryRecord>& h, bool walls = false) {
  GroupHandle g = walls ? w.group(jampack_group, "wall_history", h5md_wall_history_group)
                        : w.group(jampack_group, "contact_history", h5md_contact_history_group);
  // One dataset at a time, each from its own short-lived buffer (a run's peak memory is here).
  const hsize_t n = h.size();
  if (walls) {
    std::vector<std::int64_t> particle(n);
    for (hsize_t k = 0; k < n; ++k) particle[k] = h[k].id_i;
    plain_dataset(w, g.get(), "particle", H5T_STD_I64LE, H5T_NATIVE_INT64, {n}, particle.data());
  } else {
    std::vector<std::int64_t> pairs(2 * n);
    for (hsize_t k = 0; k < n; ++k) {
      pairs[2 * k] = h[k].id_i;
      pairs[2 * k + 1] = h[k].id_j;
    }
    plain_dataset(w, g.get(), "pairs", H5T_STD_I64LE, H5T_NATIVE_INT64, {n, 2}, pairs.data());
  }
  auto vector_set = [&](const char* name, auto member) {
    std::vector<double> v(3 * n);
    for (hsize_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) v[3 * k + c] = (h[k].*member)[c];
    plain_dataset(w, g.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3}, v.data());
  };
  vector_set("tangential", &ContactHistoryRecord::xi);
  vector_set("rolling", &ContactHistoryRecord::xi_roll);
  std::vector<double> twist(n);
  for (hsize_t k = 0; k < n; ++k) twist[k] = h[k].xi_twist;
  plain_dataset(w, g.get(), "twisting", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, twist.data());
}

void write_contents(const Writer& w, const Snapshot& s, const Provenance& provenance) {
  const hid_t file = w.file();
  {
    GroupHandle h5md = w.group(file, "h5md", "/h5md");
    w.int_attribute(h5md.get(), "version", {1, 1}, false, "/h5md");
    GroupHandle author = w.group(h5md.get(), "author", "/h5md/author");
    w.string_attribute(author.get(), "name", {author_name()}, true, "/h5md/author");
    GroupHandle creator = w.group(h5md.get(), "creator", "/h5md/creator");
    w.string_attribute(creator.get(), "name", {provenance.program}, true, "/h5md/creator");
    w.string_attribute(creator.get(), "version", {provenance.version}, true, "/h5md/creator");
  }
  GroupHandle particles = w.group(file, "particles", "/particles");
  const std::string all_path = h5md_particles_group;
  GroupHandle all = w.group(particles.get(), "all", all_path);
  const Particles& p = s.particles;
  const hsize_t n = p.size();
  // position first: it owns step and time, which the box and the other elements link to.
  w.element(all.get(), "position", all_path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
            p.position.data(), s);
  {
    const std::string box_path = all_path + "/box";
    GroupHandle box = w.group(all.get(), "box", box_path);
    w.int_attribute(box.get(), "dimension", {3}, true, box_path);
    std::vector<std::string> boundary;
    for (bool periodic : s.periodic) boundary.push_back(periodic ? "periodic" : "none");
    w.string_attribute(box.get(), "boundary", boundary, false, box_path);
    // Rows of edges are the edge vectors a, b, c: the columns of the cell matrix.
    const Eigen::Matrix3d edges = s.box.matrix().transpose();
    double rows[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rows[3 * i + j] = edges(i, j);
    w.element(box.get(), "edges", box_path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3, 3}, rows, s);
    w.element(box.get(), "offset", box_path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3},
              s.box.origin().data(), s);
  }
  w.element(all.get(), "id", all_path, H5T_STD_I64LE, H5T_NATIVE_INT64, {n}, p.id.data(), s);
  w.element(all.get(), "species", all_path, H5T_STD_I32LE, H5T_NATIVE_INT, {n}, p.type.data(), s);
  const auto doubles = [&](const char* name, const std::vector<double>& v, hsize_t per) {
    if (v.empty()) return;
    std::vector<hsize_t> dims{n};
    if (per > 1) dims.push_back(per);
    w.element(all.get(), name, all_path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, v.data(), s);
  };
  doubles("velocity", p.velocity, 3);
  if (p.has_image())
    w.element(all.get(), "image", all_path, H5T_STD_I32LE, H5T_NATIVE_INT, {n, 3}, p.image.data(),
              s);
  doubles("radius", p.radius, 1);
  doubles("density", p.density, 1);
  doubles("omega", p.omega, 3);
  doubles("force", p.force, 3);
  doubles("torque", p.torque, 3);
  for (const ParticleProperty& c : s.properties) {  // double in memory; HDF5 converts integers exactly
    if (c.values.size() != n)
      throw std::logic_error(fmt::format("write_h5md: property {} has {} values for {} particles", c.name, c.values.size(), n));
    w.element(all.get(), c.name.c_str(), all_path, c.integer ? H5T_STD_I32LE : H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n},
              c.values.data(), s);
  }

  GroupHandle jampack = w.group(file, "jampack", "/jampack");
  const std::pair<const char*, const std::string*> attributes[] = {
      {"program", &provenance.program},
      {"version", &provenance.version},
      {"command_line", &provenance.command_line},
      {"input_path", &provenance.input_path},
      {"input_checksum", &provenance.input_checksum}};
  for (const auto& [name, value] : attributes)
    w.string_attribute(jampack.get(), name, {*value}, true, "/jampack");
  if (!provenance.extra.empty())
    w.string_attribute(jampack.get(), "extra", provenance.extra, false, "/jampack");
  if (!s.scene_parameters.empty())
    w.string_attribute(jampack.get(), "scene", {s.scene_parameters}, true, "/jampack");
  if (!s.run_case.empty()) {
    w.string_attribute(jampack.get(), "run_case", {s.run_case}, true, "/jampack");
    w.string_attribute(jampack.get(), "run_initial", {s.run_initial}, true, "/jampack");
  }
  if (!s.contact_history.empty()) write_contact_history(w, jampack.get(), s.contact_history);
  if (!s.wall_history.empty()) write_contact_history(w, jampack.get(), s.wall_history, true);
  if (!s.run_state.empty()) {
    GroupHandle g = w.group(jampack.get(), "run_state", "/jampack/run_state");
    std::vector<std::string> names;
    for (const auto& [name, values] : s.run_state) {
      names.push_back(name);
      plain_dataset(w, g.get(), name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    {static_cast<hsize_t>(values.size())}, values.data());
    }
    w.string_attribute(g.get(), "names", names, false, "/jampack/run_state");
  }
  if (!s.list_reference_position.empty()) {
    GroupHandle g = w.group(jampack.get(), "neighbour_list", "/jampack/neighbour_list");
    const hsize_t n_ref = s.list_reference_position.size() / 3;
    SpaceHandle one(w.check(H5Screate(H5S_SCALAR), "/jampack/neighbour_list"));
    AttributeHandle a(w.check(H5Acreate2(g.get(), "skin", H5T_IEEE_F64LE, one.get(), H5P_DEFAULT, H5P_DEFAULT), "/jampack/neighbour_list@skin"));
    w.check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &s.list_skin), "/jampack/neighbour_list@skin");
    plain_dataset(w, g.get(), "reference_position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n_ref, 3},
                  s.list_reference_position.data());
  }
}

}  // namespace

void write_h5md(const std::string& path, const std::string& name, const Snapshot& snapshot,
                const Provenance& provenance) {
  // Built in memory and written as one checked image (core/io/hdf5_image.hpp: HDF5 1.10 cannot
  // fail cleanly writing to a full disk).
  FileHandle file = create_in_memory(name);
  write_contents(Writer(file.get(), name), snapshot, provenance);
  write_image(file, path, name);
}

}  // namespace jampack::io
