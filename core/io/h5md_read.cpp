// Reading H5MD files (the layout: core/io/h5md.hpp), each dataset's shape, type and stored size
// checked before it is read; every failure an InputError naming the file and the object.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <hdf5.h>
#include <vector>

#include "core/errors.hpp"
#include "core/io/frames.hpp"
#include "core/io/h5md.hpp"
#include "core/io/hdf5_handle.hpp"
#include "core/io/isolated_read.hpp"
#include "core/memory.hpp"

namespace jampack::io {
namespace {

using namespace hdf5;

// HDF5 prints its error stack by default; jampack reports errors itself.
void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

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
  if (r.exists(h5md_particles_group)) return h5md_particles_group;
  if (!r.exists("/particles")) r.fail("/particles", "missing group (expected /particles/all)");
  const std::vector<std::string> names = link_names(r.file(), "/particles");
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
  for (const auto& [name, field] : {std::pair{"run_case", &s.run_case}, std::pair{"run_initial", &s.run_initial}})
    if (r.exists("/jampack") && H5Aexists_by_name(r.file(), "/jampack", name, H5P_DEFAULT) > 0) {
      const std::vector<std::string> text = r.string_attribute("/jampack", name);
      if (text.size() != 1) r.fail(fmt::format("/jampack@{}", name), "expected one string");
      *field = text[0];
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
    const std::string base = walls ? h5md_wall_history_group : h5md_contact_history_group;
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

}  // namespace jampack::io
