#include "core/io/h5md.hpp"
#include "core/io/isolated_read.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <hdf5.h>
#include <vector>

#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/frames.hpp"
#include "core/io/hdf5_handle.hpp"
#include "core/io/hdf5_image.hpp"

namespace jampack::io {
namespace {

using namespace hdf5;

// HDF5 prints its error stack by default; jampack reports errors itself.
void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

constexpr const char* particles_path = "/particles/all";
constexpr hsize_t particles_per_chunk = 32768;

// ---------------------------------------------------------------------------------------------
// Writing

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
    const std::string position = std::string(particles_path) + "/position";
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

// /jampack/contact_history (the frame written): pairs [P][2] int64 (id_i < id_j), tangential
// [P][3], rolling [P][3] double (spring lengths), twisting [P] double (radians). Contiguous.
constexpr const char* history_path = "/jampack/contact_history";

void plain_dataset(const Writer& w, hid_t parent, const char* name, hid_t file_type,
                   hid_t memory_type, const std::vector<hsize_t>& dims, const void* data) {
  const std::string path = std::string("/jampack/") + name;
  SpaceHandle space(w.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), path));
  PropertyHandle dcpl(w.check(H5Pcreate(H5P_DATASET_CREATE), path));
  w.check(H5Pset_obj_track_times(dcpl.get(), false), path);
  DatasetHandle d(w.check(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), path));
  w.check(H5Dwrite(d.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path);
}

// /jampack/wall_history: the flat-wall springs, particle [P] int64 (ids), tangential [P][3],
// rolling [P][3], twisting [P].
constexpr const char* wall_history_path = "/jampack/wall_history";

void write_contact_history(const Writer& w, hid_t jampack_group,
                           const std::vector<ContactHistoryRecord>& h, bool walls = false) {
  GroupHandle g = walls ? w.group(jampack_group, "wall_history", wall_history_path)
                        : w.group(jampack_group, "contact_history", history_path);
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
  const std::string all_path = particles_path;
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

// ---------------------------------------------------------------------------------------------
// Reading

std::string shape(const std::vector<hsize_t>& dims) {
  std::string s;
  for (hsize_t d : dims) s += fmt::format("[{}]", d);
  return s.empty() ? "a scalar" : s;
}

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    if (std::FILE* f = std::fopen(path.c_str(), "rb"))
      std::fclose(f);
    else
      throw InputError(fmt::format("{}: cannot open for reading", path));
    file_ = FileHandle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!file_.valid())
      throw InputError(fmt::format("{}: not an HDF5 file (H5MD files are HDF5), or damaged", path));
  }

  [[noreturn]] void fail(const std::string& object, std::string_view message) const {
    throw InputError(fmt::format("{}: {}: {}", path_, object, message));
  }

  // Whether `object` exists (every link along its path).
  bool exists(const std::string& object) const { return path_exists(file_.get(), object); }
  bool is_group(const std::string& object) const {
    ObjectHandle o(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT));
    return o.valid() && H5Iget_type(o.get()) == H5I_GROUP;
  }
  hid_t file() const { return file_.get(); }
  const std::string& path() const { return path_; }

  DatasetHandle open_dataset(const std::string& object) const {
    if (!exists(object)) fail(object, "missing dataset");
    DatasetHandle d(H5Dopen2(file_.get(), object.c_str(), H5P_DEFAULT));
    if (!d.valid()) fail(object, "expected a dataset, which HDF5 could not open");
    return d;
  }

  static std::vector<hsize_t> dims_of(hid_t space) { return extent_of(space); }

  // What HDF5 1.10 would read without checking (fuzzing, RELIABILITY.md F3-F8): the file's element
  // type must be a number of 1-8 bytes, and a compact or contiguous dataset must store at least its
  // shape's bytes, within the file. A damaged file otherwise reads past HDF5's buffers or through a
  // null one (SIGSEGV) instead of being refused.
  void check_storage(hid_t dataset, const std::string& object, const std::vector<hsize_t>& dims) const {
    TypeHandle type(H5Dget_type(dataset));
    const H5T_class_t kind = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    const std::size_t size = type.valid() ? H5Tget_size(type.get()) : 0;
    if ((kind != H5T_INTEGER && kind != H5T_FLOAT) || size < 1 || size > 8)
      fail(object, "expected a dataset of integers or floating-point numbers of 1 to 8 bytes");
    double bytes = static_cast<double>(size);
    for (hsize_t k : dims) bytes *= static_cast<double>(k);
    PropertyHandle dcpl(H5Dget_create_plist(dataset));
    const H5D_layout_t layout = dcpl.valid() ? H5Pget_layout(dcpl.get()) : H5D_LAYOUT_ERROR;
    if (layout == H5D_LAYOUT_ERROR) fail(object, "HDF5 could not read the dataset's layout");
    const auto stored = static_cast<double>(H5Dget_storage_size(dataset));
    // A shape is a claim: what the file stores must be able to hold it. Chunks may be compressed
    // (deflate reaches ~1000:1 on constant data) or not written at all (fill values), so a chunked
    // dataset may claim up to 1100 times its stored bytes plus 64 MB, no more: a damaged or forged
    // file otherwise makes HDF5 and jampack fill gigabytes of fill values.
    if (bytes > 1100 * stored + 64e6)
      fail(object, fmt::format("claims {} of {}-byte numbers ({:.3g} bytes) but the file stores "
                               "{:.3g} bytes of it; the file is damaged or incomplete",
                               shape(dims), size, bytes, stored));
    if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS) return;  // chunked: HDF5 checks each chunk
    if (layout == H5D_CONTIGUOUS && stored == 0) return;  // not written: HDF5 reads the fill value
    if (stored < bytes)
      fail(object, fmt::format("stores {} bytes, but its shape {} of {}-byte numbers needs {}; the "
                               "file is damaged",
                               stored, shape(dims), size, bytes));
    if (layout == H5D_CONTIGUOUS) {
      const haddr_t offset = H5Dget_offset(dataset);
      hsize_t file_size = 0;
      if (offset == HADDR_UNDEF || H5Fget_filesize(file_.get(), &file_size) < 0 ||
          static_cast<double>(offset) + bytes > static_cast<double>(file_size))
        fail(object, fmt::format("its data ({} bytes at offset {}) lie outside the file ({} "
                                 "bytes); the file is damaged",
                                 bytes, offset, file_size));
    }
  }

  // Row `row` of the first axis of a dataset (or the whole dataset if `row` < 0), converted to the
  // memory type; returns the dimensions of what was read.
  template <typename T>
  std::vector<hsize_t> read(const std::string& object, long row, hid_t memory_type,
                            std::vector<T>& out) const {
    DatasetHandle d = open_dataset(object);
    SpaceHandle space(H5Dget_space(d.get()));
    std::vector<hsize_t> dims = dims_of(space.get());
    std::vector<hsize_t> sample = dims;
    if (row >= 0) {
      if (dims.empty()) fail(object, "expected a time axis, found a scalar dataset");
      if (static_cast<hsize_t>(row) >= dims[0])
        fail(object, fmt::format("has {} samples, sample {} requested", dims[0], row));
      sample.erase(sample.begin());
      std::vector<hsize_t> start(dims.size(), 0), count = dims;
      start[0] = static_cast<hsize_t>(row);
      count[0] = 1;
      if (H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr) < 0)
        fail(object, "HDF5 could not select the sample");
    }
    // The shape comes from the file: its size is checked against memory before anything is
    // allocated (a dataset of 1e10 particles in a small file is a claim, not data).
    double elements = 1;
    for (hsize_t k : sample) elements *= static_cast<double>(k);
    check_memory(elements * sizeof(T),
                 fmt::format("{}: {} of shape {}", path_, object, shape(sample)));
    check_storage(d.get(), object, dims);
    hsize_t total = 1;
    for (hsize_t k : sample) total *= k;
    resize_large(out, total);
    if (total == 0) return sample;
    // The memory space has the selection's own shape (1 x N x 3 for a sample): with a flat memory
    // space of the same size HDF5 1.10 falls back to element-wise iteration (H5S_select_iterate),
    // about 10 times slower (BENCHMARKS.md).
    std::vector<hsize_t> memory_dims = dims;
    if (row >= 0) memory_dims[0] = 1;
    SpaceHandle memory(memory_dims.empty()
                           ? H5Screate(H5S_SCALAR)
                           : H5Screate_simple(static_cast<int>(memory_dims.size()),
                                              memory_dims.data(), nullptr));
    if (H5Dread(d.get(), memory_type, memory.get(), row >= 0 ? space.get() : H5S_ALL, H5P_DEFAULT,
                out.data()) < 0)
      fail(object, memory_type == H5T_NATIVE_DOUBLE ? "cannot be read as numbers"
                                                    : "cannot be read as integers");
    return sample;
  }

  // The step or time dataset of a time-dependent element, one value per sample: explicit (a
  // dataset of `samples` values) or fixed (a scalar increment, value i = offset + i * increment,
  // with the optional `offset` attribute; H5MD 1.1, "Time-dependent data").
  template <typename T>
  std::vector<T> series(const std::string& object, hsize_t samples, hid_t memory_type) const {
    std::vector<T> values;
    const std::vector<hsize_t> dims = read(object, -1, memory_type, values);
    if (dims.empty()) {
      T offset = 0;
      if (H5Aexists_by_name(file_.get(), object.c_str(), "offset", H5P_DEFAULT) > 0) {
        AttributeHandle a(
            H5Aopen_by_name(file_.get(), object.c_str(), "offset", H5P_DEFAULT, H5P_DEFAULT));
        if (H5Aread(a.get(), memory_type, &offset) < 0)
          fail(object + "@offset", "expected a number");
      }
      const T increment = values[0];
      values.resize(samples);
      for (hsize_t i = 0; i < samples; ++i) values[i] = offset + static_cast<T>(i) * increment;
    } else if (dims.size() != 1 || dims[0] != samples) {
      fail(object, fmt::format("expected {} values, one per sample of value", samples));
    }
    return values;
  }

  // One sample of `element` at `step`: a time-dependent group, or a time-independent dataset.
  template <typename T>
  std::vector<hsize_t> sample_at_step(const std::string& element, std::int64_t step,
                                      hid_t memory_type, std::vector<T>& out) const {
    if (!is_group(element)) return read(element, -1, memory_type, out);
    const std::string value = element + "/value";
    DatasetHandle d = open_dataset(value);
    SpaceHandle space(H5Dget_space(d.get()));
    const std::vector<hsize_t> dims = dims_of(space.get());
    if (dims.empty()) fail(value, "expected a time axis, found a scalar dataset");
    const auto all = series<std::int64_t>(element + "/step", dims[0], H5T_NATIVE_INT64);
    const auto at = std::find(all.begin(), all.end(), step);
    if (at == all.end())
      fail(element + "/step",
           fmt::format("no sample at step {}, the step of the position read", step));
    return read(value, static_cast<long>(at - all.begin()), memory_type, out);
  }

  std::vector<std::string> string_attribute(const std::string& object, const char* name) const {
    const std::string where = object + "@" + name;
    if (!exists(object) || H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) <= 0)
      fail(where, "missing attribute");
    AttributeHandle a(H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT));
    TypeHandle type(H5Aget_type(a.get()));
    SpaceHandle space(H5Aget_space(a.get()));
    if (H5Tget_class(type.get()) != H5T_STRING) fail(where, "expected strings");
    const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
    std::vector<std::string> values;
    if (H5Tis_variable_str(type.get()) > 0) {
      std::vector<char*> pointers(count, nullptr);
      TypeHandle memory(H5Tcopy(H5T_C_S1));
      H5Tset_size(memory.get(), H5T_VARIABLE);
      H5Tset_cset(memory.get(), H5Tget_cset(type.get()));  // HDF5 converts no character sets
      if (H5Aread(a.get(), memory.get(), pointers.data()) < 0)
        fail(where, "cannot be read as strings");
      for (char* s : pointers) {
        values.emplace_back(s ? s : "");
        H5free_memory(s);
      }
    } else {
      const std::size_t width = H5Tget_size(type.get());
      std::string buffer(width * count, '\0');
      if (H5Aread(a.get(), type.get(), buffer.data()) < 0) fail(where, "cannot be read as strings");
      for (std::size_t i = 0; i < count; ++i) {
        std::string s = buffer.substr(i * width, width);
        s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
        s.erase(s.find_last_not_of(' ') + 1);
        values.push_back(s);
      }
    }
    return values;
  }

  std::vector<int> int_attribute(const std::string& object, const char* name) const {
    const std::string where = object + "@" + name;
    if (!exists(object) || H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) <= 0)
      fail(where, "missing attribute");
    AttributeHandle a(H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT));
    SpaceHandle space(H5Aget_space(a.get()));
    std::vector<int> values(
        static_cast<std::size_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space.get()), 0)));
    if (values.empty() || H5Aread(a.get(), H5T_NATIVE_INT, values.data()) < 0)
      fail(where, "expected integers");
    return values;
  }

 private:
  std::string path_;
  FileHandle file_;
};

// The particles group: `all`, or the only group in /particles.
std::string particles_group(const Reader& r) {
  if (r.exists(particles_path)) return particles_path;
  if (!r.exists("/particles")) r.fail("/particles", "missing group (expected /particles/all)");
  std::vector<std::string> names;
  GroupHandle g(H5Gopen2(r.file(), "/particles", H5P_DEFAULT));
  H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->push_back(name);
        return 0;
      },
      &names);
  if (names.size() != 1)
    r.fail("/particles",
           fmt::format("expected a group 'all' or exactly one group, found {}", names.size()));
  return "/particles/" + names[0];
}

Box read_box(const Reader& r, const std::string& group, std::int64_t step,
             std::array<bool, 3>& periodic) {
  const std::string box = group + "/box";
  const std::vector<int> dimension = r.int_attribute(box, "dimension");
  if (dimension.size() != 1 || dimension[0] != 3)
    r.fail(box + "@dimension",
           fmt::format("expected 3, found {}", dimension.empty() ? 0 : dimension[0]));
  const std::vector<std::string> boundary = r.string_attribute(box, "boundary");
  if (boundary.size() != 3) r.fail(box + "@boundary", "expected 3 strings");
  for (int k = 0; k < 3; ++k) {
    if (boundary[k] != "periodic" && boundary[k] != "none")
      r.fail(box + "@boundary",
             fmt::format("expected 'periodic' or 'none', found '{}'", boundary[k]));
    periodic[k] = boundary[k] == "periodic";
  }
  std::vector<double> edges;
  const std::string edges_path = box + "/edges";
  if (!r.exists(edges_path)) r.fail(edges_path, "missing (jampack needs the box)");
  const std::vector<hsize_t> dims = r.sample_at_step(edges_path, step, H5T_NATIVE_DOUBLE, edges);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  if (dims == std::vector<hsize_t>{3}) {
    H.diagonal() << edges[0], edges[1], edges[2];
  } else if (dims == std::vector<hsize_t>{3, 3}) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) H(j, i) = edges[3 * i + j];  // row i of edges is column i of H
  } else {
    r.fail(edges_path, fmt::format("expected [3] or [3][3] per sample, found {}", shape(dims)));
  }
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const std::string offset_path = box + "/offset";
  if (r.exists(offset_path)) {
    std::vector<double> offset;
    if (r.sample_at_step(offset_path, step, H5T_NATIVE_DOUBLE, offset) != std::vector<hsize_t>{3})
      r.fail(offset_path, "expected [3] per sample");
    origin << offset[0], offset[1], offset[2];
  }
  return Box::from_matrix(origin, H, fmt::format("{}: {}", r.path(), edges_path));
}

}  // namespace

// HDF5 1.10 crashes on some damaged files: the parse runs in a child process
// (core/io/isolated_read.hpp), whose crash is an InputError naming the file.
// A damaged file can also make it loop: the child gets 30 s plus 1 s per 50 MB of file.
Snapshot read_h5md(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  const double limit = 30 + (ec ? 0.0 : static_cast<double>(bytes) / 50e6);
  return read_isolated(path, [&] { return read_h5md_in_process(path, options); }, limit);
}

Snapshot read_h5md_in_process(const std::string& path, const ReadOptions& options) {
  silence_hdf5();
  const Reader r(path);
  if (!r.exists("/h5md")) r.fail("/h5md", "missing group; expected an H5MD file");
  const std::vector<int> version = r.int_attribute("/h5md", "version");
  if (version.size() != 2 || version[0] != 1)
    r.fail("/h5md@version", "expected H5MD version [1, x]");
  const std::string group = particles_group(r);
  const std::string position = group + "/position";
  if (!r.exists(position)) r.fail(position, "missing element");

  Snapshot s;
  std::vector<double> coordinates;
  DatasetHandle value = r.open_dataset(position + "/value");
  const std::vector<hsize_t> dims = Reader::dims_of(SpaceHandle(H5Dget_space(value.get())).get());
  if (dims.size() != 3 || dims[2] != 3)
    r.fail(position + "/value", fmt::format("expected [frames][N][3], found {}", shape(dims)));
  const auto frame =
      static_cast<long>(frame_index(options.frame, dims[0], path + ": " + position + "/value"));
  const auto row = static_cast<std::size_t>(frame);
  s.step = r.series<std::int64_t>(position + "/step", dims[0], H5T_NATIVE_INT64)[row];
  s.frames_in_file = dims[0];
  if (r.exists(position + "/time"))  // time is optional in H5MD
    s.time = r.series<double>(position + "/time", dims[0], H5T_NATIVE_DOUBLE)[row];
  r.read(position + "/value", frame, H5T_NATIVE_DOUBLE, coordinates);
  const hsize_t n = dims[1];
  Particles& p = s.particles;
  p.position = std::move(coordinates);
  p.resize(n);
  s.box = read_box(r, group, s.step, s.periodic);

  // The other elements, each optional, at the step of the position read.
  const auto element = [&](const char* name, hid_t memory_type, auto& out, hsize_t per) {
    const std::string object = group + "/" + name;
    if (!r.exists(object)) return;
    const std::vector<hsize_t> got = r.sample_at_step(object, s.step, memory_type, out);
    std::vector<hsize_t> want{n};
    if (per > 1) want.push_back(per);
    if (got != want)
      r.fail(object, fmt::format("expected {} per sample, found {}", shape(want), shape(got)));
  };
  element("id", H5T_NATIVE_INT64, p.id, 1);
  element("species", H5T_NATIVE_INT, p.type, 1);
  if (options.positions_only) return s;
  element("velocity", H5T_NATIVE_DOUBLE, p.velocity, 3);
  element("image", H5T_NATIVE_INT, p.image, 3);
  element("radius", H5T_NATIVE_DOUBLE, p.radius, 1);
  element("density", H5T_NATIVE_DOUBLE, p.density, 1);
  element("omega", H5T_NATIVE_DOUBLE, p.omega, 3);
  element("force", H5T_NATIVE_DOUBLE, p.force, 3);
  element("torque", H5T_NATIVE_DOUBLE, p.torque, 3);
  if (r.exists("/jampack") &&
      H5Aexists_by_name(r.file(), "/jampack", "scene", H5P_DEFAULT) > 0) {
    const std::vector<std::string> scene = r.string_attribute("/jampack", "scene");
    if (scene.size() != 1) r.fail("/jampack@scene", "expected one string");
    s.scene_parameters = scene[0];
  }
  if (r.exists("/jampack/run_state")) {
    for (const std::string& name : r.string_attribute("/jampack/run_state", "names")) {
      const std::string object = "/jampack/run_state/" + name;
      if (name.empty() || name.find('/') != std::string::npos || !r.exists(object))
        r.fail("/jampack/run_state@names", fmt::format("names a dataset '{}' that is not there", name));
      std::vector<double>& values = s.run_state[name];
      const auto d = r.read(object, -1, H5T_NATIVE_DOUBLE, values);
      if (d.size() != 1) r.fail(object, fmt::format("expected a list of numbers, found {}", shape(d)));
    }
  }
  if (r.exists("/jampack/neighbour_list/reference_position")) {
    const std::string object = "/jampack/neighbour_list/reference_position";
    const auto d = r.read(object, -1, H5T_NATIVE_DOUBLE, s.list_reference_position);
    if (d != std::vector<hsize_t>{n, 3}) r.fail(object, fmt::format("expected [{}][3], found {}", n, shape(d)));
    AttributeHandle a(H5Aopen_by_name(r.file(), "/jampack/neighbour_list", "skin", H5P_DEFAULT, H5P_DEFAULT));
    if (!a.valid() || H5Aread(a.get(), H5T_NATIVE_DOUBLE, &s.list_skin) < 0 || !(s.list_skin > 0))
      r.fail("/jampack/neighbour_list@skin", "expected a positive number");
  }
  // The pair springs (pairs [P][2], id_i < id_j) and the wall springs (particle [P]).
  for (const bool walls : {false, true}) {
    const std::string base = walls ? wall_history_path : history_path;
    if (!r.exists(base)) continue;
    std::vector<std::int64_t> ids;
    std::vector<double> xi, roll, twist;
    const std::string id_set = base + (walls ? "/particle" : "/pairs");
    const auto pd = r.read(id_set, -1, H5T_NATIVE_INT64, ids);
    if (walls ? pd.size() != 1 : (pd.size() != 2 || pd[1] != 2))
      r.fail(id_set, fmt::format("expected {}, found {}", walls ? "[P]" : "[P][2]", shape(pd)));
    const hsize_t P = pd[0];
    const auto xd = r.read(base + "/tangential", -1, H5T_NATIVE_DOUBLE, xi);
    const auto rd = r.read(base + "/rolling", -1, H5T_NATIVE_DOUBLE, roll);
    const auto td = r.read(base + "/twisting", -1, H5T_NATIVE_DOUBLE, twist);
    if (xd != std::vector<hsize_t>{P, 3}) r.fail(base + "/tangential", fmt::format("expected [{}][3], found {}", P, shape(xd)));
    if (rd != std::vector<hsize_t>{P, 3}) r.fail(base + "/rolling", fmt::format("expected [{}][3], found {}", P, shape(rd)));
    if (td != std::vector<hsize_t>{P}) r.fail(base + "/twisting", fmt::format("expected [{}], found {}", P, shape(td)));
    auto& records = walls ? s.wall_history : s.contact_history;
    records.resize(P);
    for (hsize_t k = 0; k < P; ++k) {
      auto& c = records[k];
      c.id_i = walls ? ids[k] : ids[2 * k];
      c.id_j = walls ? 0 : ids[2 * k + 1];
      if (!walls && !(c.id_i < c.id_j)) r.fail(id_set, fmt::format("row {}: expected id_i < id_j, found {} {}", k, c.id_i, c.id_j));
      for (int a = 0; a < 3; ++a) {
        c.xi[a] = xi[3 * k + a];
        c.xi_roll[a] = roll[3 * k + a];
      }
      c.xi_twist = twist[k];
      if (!std::isfinite(c.xi_twist) || !std::isfinite(c.xi[0] + c.xi[1] + c.xi[2] + c.xi_roll[0] + c.xi_roll[1] + c.xi_roll[2]))
        r.fail(base, fmt::format("row {}: a spring is NaN or infinite", k));
    }
  }
  return s;
}

void write_h5md(const std::string& path, const std::string& name, const Snapshot& snapshot,
                const Provenance& provenance) {
  // Built in memory and written as one checked image (core/io/hdf5_image.hpp: HDF5 1.10 cannot
  // fail cleanly writing to a full disk).
  FileHandle file = create_in_memory(name);
  write_contents(Writer(file.get(), name), snapshot, provenance);
  write_image(file, path, name);
}

}  // namespace jampack::io
