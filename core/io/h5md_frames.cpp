#include "core/io/h5md_frames.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "core/errors.hpp"
#include "core/io/h5md.hpp"
#include "core/io/hdf5_image.hpp"
#include "core/io/output_files.hpp"

namespace jampack::io {
namespace {

using namespace hdf5;

constexpr const char* all_path = "/particles/all";
constexpr const char* position_path = "/particles/all/position";

// One per-frame element of a snapshot: its value dataset, memory type, the shape of one sample and
// the data (null: the snapshot has no such element).
struct Element {
  std::string value;  // e.g. /particles/all/velocity/value
  hid_t memory_type;
  std::vector<hsize_t> sample;
  const void* data;
};

// The elements write_h5md writes (core/io/h5md_write.cpp, write_contents), each with the data of `s`
// or null where `s` lacks it, and its extra properties (s.properties). `edges` holds the rows of the box's edge vectors.
std::vector<Element> frame_elements(const Snapshot& s, const double (&edges)[9]) {
  const Particles& p = s.particles;
  const hsize_t n = p.size();
  const auto path = [](const char* name) { return fmt::format("{}/{}/value", all_path, name); };
  const auto doubles = [&](const char* name, const std::vector<double>& v, hsize_t per) {
    std::vector<hsize_t> sample{n};
    if (per > 1) sample.push_back(per);
    return Element{path(name), H5T_NATIVE_DOUBLE, sample, v.empty() ? nullptr : v.data()};
  };
  std::vector<Element> elements = {
      doubles("position", p.position, 3),
      Element{path("box/edges"), H5T_NATIVE_DOUBLE, {3, 3}, edges},
      Element{path("box/offset"), H5T_NATIVE_DOUBLE, {3}, s.box.origin().data()},
      Element{path("id"), H5T_NATIVE_INT64, {n}, p.id.data()},
      Element{path("species"), H5T_NATIVE_INT, {n}, p.type.data()},
      doubles("velocity", p.velocity, 3),
      Element{path("image"), H5T_NATIVE_INT, {n, 3}, p.has_image() ? p.image.data() : nullptr},
      doubles("radius", p.radius, 1),
      doubles("density", p.density, 1),
      doubles("omega", p.omega, 3),
      doubles("force", p.force, 3),
      doubles("torque", p.torque, 3),
  };
  for (const ParticleProperty& c : s.properties)
    elements.push_back(Element{fmt::format("{}/{}/value", all_path, c.name), H5T_NATIVE_DOUBLE, {n}, c.values.data()});
  return elements;
}

class Trajectory {
 public:
  Trajectory(FileHandle& file, std::string path) : file_(file), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& object, std::string_view message) const {
    throw InputError(fmt::format("{}: {}: {}", path_, object, message));
  }
  bool exists(const std::string& object) const { return path_exists(file_.get(), object); }
  DatasetHandle open(const std::string& object) const {
    DatasetHandle d(exists(object) ? H5Dopen2(file_.get(), object.c_str(), H5P_DEFAULT) : -1);
    if (!d.valid()) fail(object, "missing dataset (not a jampack trajectory)");
    return d;
  }
  std::vector<hsize_t> dims(const DatasetHandle& d) const { return extent_of(SpaceHandle(H5Dget_space(d.get())).get()); }
  // The number of samples along the time axis of `object`.
  hsize_t samples(const std::string& object) const {
    const std::vector<hsize_t> d = dims(open(object));
    if (d.empty()) fail(object, "expected a time axis, found a scalar");
    return d[0];
  }
  template <typename T>
  std::vector<T> read_all(const std::string& object, hid_t memory_type) const {
    DatasetHandle d = open(object);
    const std::vector<hsize_t> shape = dims(d);
    if (shape.size() != 1) fail(object, "expected one value per frame");
    std::vector<T> out(shape[0]);
    if (!out.empty() && H5Dread(d.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail(object, "cannot be read");
    return out;
  }

  // Appends one sample (shape `sample`) to the time axis of `object`.
  void append(const std::string& object, hid_t memory_type, const std::vector<hsize_t>& sample,
              const void* data) const {
    DatasetHandle d = open(object);
    std::vector<hsize_t> shape = dims(d);
    if (shape.size() != sample.size() + 1 || !std::equal(sample.begin(), sample.end(), shape.begin() + 1))
      fail(object, fmt::format("the frame's shape {} differs from the earlier frames' {}",
                               shape_text(sample), shape_text({shape.begin() + std::min<std::size_t>(1, shape.size()), shape.end()})));
    const hsize_t row = shape[0];
    ++shape[0];
    if (H5Dset_extent(d.get(), shape.data()) < 0) fail(object, "HDF5 could not extend it (in memory)");
    SpaceHandle space(H5Dget_space(d.get()));
    std::vector<hsize_t> start(shape.size(), 0), count = shape;
    start[0] = row;
    count[0] = 1;
    SpaceHandle memory(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
    hsize_t total = 1;
    for (hsize_t k : sample) total *= k;
    if (total == 0) return;
    if (H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
        H5Dwrite(d.get(), memory_type, memory.get(), space.get(), H5P_DEFAULT, data) < 0)
      fail(object, "HDF5 could not write the frame (in memory)");
  }

  // Cuts the time axis of `object` to `keep` samples.
  void cut(const std::string& object, hsize_t keep) const {
    DatasetHandle d = open(object);
    std::vector<hsize_t> shape = dims(d);
    if (shape.empty()) fail(object, "expected a time axis, found a scalar");
    shape[0] = std::min(shape[0], keep);
    if (H5Dset_extent(d.get(), shape.data()) < 0) fail(object, "HDF5 could not cut it (in memory)");
  }

  // The observable datasets /observables/<name>/value.
  std::vector<std::string> observables() const { return children("/observables"); }

  // The names of the links in `group` (none if it does not exist), in name order.
  std::vector<std::string> children(const std::string& group) const {
    return exists(group) ? link_names(file_.get(), group) : std::vector<std::string>{};
  }

  // Creates /observables/<name> with value [1] int64 = v, step and time linked to position's.
  void create_observable(const std::string& name, std::int64_t v) const {
    const std::string group = "/observables/" + name;
    PropertyHandle lcpl(H5Pcreate(H5P_LINK_CREATE));
    H5Pset_create_intermediate_group(lcpl.get(), 1);
    GroupHandle g(H5Gcreate2(file_.get(), group.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT));
    if (!g.valid()) fail(group, "HDF5 could not create the group (in memory)");
    const hsize_t one = 1, unlimited = H5S_UNLIMITED;
    SpaceHandle space(H5Screate_simple(1, &one, &unlimited));
    PropertyHandle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 1, &one);
    H5Pset_obj_track_times(dcpl.get(), false);
    DatasetHandle d(H5Dcreate2(g.get(), "value", H5T_STD_I64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    if (!d.valid() || H5Dwrite(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
      fail(group + "/value", "HDF5 could not write it (in memory)");
    for (const char* link : {"step", "time"})
      if (H5Lcreate_hard(file_.get(), fmt::format("{}/{}", position_path, link).c_str(), g.get(), link,
                         H5P_DEFAULT, H5P_DEFAULT) < 0)
        fail(group + "/" + link, "HDF5 could not link it (in memory)");
  }

 private:
  static std::string shape_text(const std::vector<hsize_t>& d) {
    std::string s;
    for (hsize_t k : d) s += fmt::format("[{}]", k);
    return s.empty() ? "a scalar" : s;
  }
  FileHandle& file_;
  std::string path_;
};

Snapshot particle_data_only(const Snapshot& frame) {
  Snapshot s = frame;
  s.contact_history.clear();
  s.wall_history.clear();
  s.run_state.clear();
  s.list_reference_position.clear();
  return s;
}

// The frames of a trajectory at steps <= last_step, and all its frames (InputError if the steps
// do not increase).
std::pair<hsize_t, hsize_t> frames_through(const Trajectory& t, std::int64_t last_step) {
  const std::string step_path = fmt::format("{}/step", position_path);
  const auto steps = t.read_all<std::int64_t>(step_path, H5T_NATIVE_INT64);
  if (!std::is_sorted(steps.begin(), steps.end()))
    t.fail(step_path, "the frames' steps are not in increasing order");
  return {static_cast<hsize_t>(std::upper_bound(steps.begin(), steps.end(), last_step) - steps.begin()),
          static_cast<hsize_t>(steps.size())};
}

}  // namespace

void append_h5md_frame(const std::string& path, const Snapshot& frame, const Provenance& provenance,
                       const FrameObservables& observables) {
  const Snapshot s = particle_data_only(frame);
  double edges[9];
  const Eigen::Matrix3d rows = s.box.matrix().transpose();  // rows: the edge vectors a, b, c
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) edges[3 * i + j] = rows(i, j);
  TemporaryOutput temporary(path);
  const bool first = !std::filesystem::exists(path);
  FileHandle file;
  if (first) {  // one frame as write_h5md writes it, then loaded to add the observables
    write_h5md(temporary.temporary(), path, s, provenance);
    file = open_in_memory(temporary.temporary());
  } else {
    file = open_in_memory(path);
  }
  const Trajectory t(file, path);
  if (first) {
    for (const auto& [name, value] : observables) t.create_observable(name, value);
  } else {
    const auto steps = t.read_all<std::int64_t>(fmt::format("{}/step", position_path), H5T_NATIVE_INT64);
    if (!steps.empty() && frame.step <= steps.back())
      t.fail(fmt::format("{}/step", position_path),
             fmt::format("a frame at step {} cannot follow the last frame's step {}", frame.step, steps.back()));
    std::vector<std::string> in_frame;
    for (const Element& e : frame_elements(s, edges)) {
      const bool in_file = t.exists(e.value);
      if (in_file != (e.data != nullptr))
        t.fail(e.value, in_file ? "the earlier frames have it, the new frame has not"
                                : "the new frame has it, the earlier frames have not");
      if (e.data) t.append(e.value, e.memory_type, e.sample, e.data);
      if (e.data) in_frame.push_back(e.value);
    }
    for (const std::string& name : t.children(all_path)) {  // an element (property) the frame lacks
      const std::string value = fmt::format("{}/{}/value", all_path, name);
      if (name != "box" && std::find(in_frame.begin(), in_frame.end(), value) == in_frame.end())
        t.fail(value, "the earlier frames have it, the new frame has not");
    }
    t.append(fmt::format("{}/step", position_path), H5T_NATIVE_INT64, {}, &s.step);
    t.append(fmt::format("{}/time", position_path), H5T_NATIVE_DOUBLE, {}, &s.time);
    std::vector<std::string> names = t.observables(), given;
    for (const auto& [name, value] : observables) {
      given.push_back(name);
      t.append(fmt::format("/observables/{}/value", name), H5T_NATIVE_INT64, {}, &value);
    }
    std::sort(names.begin(), names.end());
    std::sort(given.begin(), given.end());
    if (names != given)
      t.fail("/observables", fmt::format("the file has [{}], the new frame [{}]", fmt::join(names, ", "),
                                         fmt::join(given, ", ")));
  }
  write_image(file, temporary.temporary(), path);
  temporary.commit();
}

std::size_t count_h5md_frames_through(const std::string& path, std::int64_t last_step) {
  FileHandle file = open_in_memory(path);
  return frames_through(Trajectory(file, path), last_step).first;
}

std::size_t truncate_h5md_frames(const std::string& path, std::int64_t last_step) {
  FileHandle file = open_in_memory(path);
  const Trajectory t(file, path);
  const std::string step_path = fmt::format("{}/step", position_path);
  const auto [keep, frames] = frames_through(t, last_step);
  if (keep == frames) return keep;
  if (keep == 0) {
    file.close();
    std::filesystem::remove(path);
    return 0;
  }
  for (const std::string& name : t.children(all_path))  // every element, extra properties too
    if (name != "box") t.cut(fmt::format("{}/{}/value", all_path, name), keep);
  for (const char* name : {"edges", "offset"}) t.cut(fmt::format("{}/box/{}/value", all_path, name), keep);
  t.cut(step_path, keep);
  t.cut(fmt::format("{}/time", position_path), keep);
  for (const std::string& name : t.observables()) t.cut(fmt::format("/observables/{}/value", name), keep);
  TemporaryOutput temporary(path);
  write_image(file, temporary.temporary(), path);
  temporary.commit();
  return keep;
}

}  // namespace jampack::io
