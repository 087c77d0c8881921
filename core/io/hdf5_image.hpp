// HDF5 files built in memory and written as one checked image.
//
// HDF5 1.10 writing to disk directly cannot fail cleanly: when the disk fills, H5Fclose fails, the
// file stays in HDF5's tables, and the library's exit handler then crashes (SIGSEGV) flushing it
// again. jampack therefore builds every HDF5 file with the core driver (in memory, no backing
// store) and writes its image with plain checked writes (TextFileWriter), to a temporary that the
// caller renames into place. The price: the file's size in memory, twice at the copy.
#pragma once
#include <string>

#include "core/io/hdf5_handle.hpp"

namespace jampack::io::hdf5 {

// A new, empty file in memory; `name` is the file named in messages.
FileHandle create_in_memory(const std::string& name);
// The file `path` loaded into memory, writable there (the file on disk is never changed through
// it); InputError naming `path` if it is not an HDF5 file.
FileHandle open_in_memory(const std::string& path);
// Writes the image of the in-memory `file` to `path` (created or truncated) and closes `file`;
// `name` is the file named in messages (the final path when `path` is a temporary).
void write_image(FileHandle& file, const std::string& path, const std::string& name);

}  // namespace jampack::io::hdf5
