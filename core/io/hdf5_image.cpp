#include "core/io/hdf5_image.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "core/errors.hpp"
#include "core/io/text_writer.hpp"

namespace jampack::io::hdf5 {
namespace {

// The core driver, growing in 16 MiB steps, without backing store.
PropertyHandle core_access() {
  PropertyHandle fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.valid() || H5Pset_fapl_core(fapl.get(), 1 << 24, 0) < 0)
    throw std::runtime_error("HDF5 could not set up an in-memory file");
  return fapl;
}

}  // namespace

FileHandle create_in_memory(const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  PropertyHandle fapl = core_access();
  // The name is only HDF5's label of the memory image: without backing store nothing is created.
  FileHandle file(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!file.valid()) throw ResourceError(fmt::format("{}: HDF5 could not create the file in memory", name));
  return file;
}

FileHandle open_in_memory(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (std::FILE* f = std::fopen(path.c_str(), "rb"))
    std::fclose(f);
  else
    throw InputError(fmt::format("{}: cannot open for reading", path));
  PropertyHandle fapl = core_access();
  FileHandle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()));
  if (!file.valid())
    throw InputError(fmt::format("{}: not an HDF5 file (H5MD files are HDF5), or damaged", path));
  return file;
}

void write_image(FileHandle& file, const std::string& path, const std::string& name) {
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0)
    throw ResourceError(fmt::format("{}: HDF5 could not complete the file in memory", name));
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size < 0) throw ResourceError(fmt::format("{}: HDF5 could not size the file image", name));
  std::vector<char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file.get(), image.data(), image.size()) != size)
    throw ResourceError(fmt::format("{}: HDF5 could not copy the file image", name));
  if (file.close() < 0) throw ResourceError(fmt::format("{}: HDF5 could not close the in-memory file", name));
  TextFileWriter out(path, name, false);
  out.write(std::string_view(image.data(), image.size()));
  out.close();
}

}  // namespace jampack::io::hdf5
