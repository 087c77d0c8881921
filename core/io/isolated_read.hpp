// Reading a file in a child process first, for a library that can crash on damaged input: HDF5
// 1.10 dereferences corrupt heap and chunk metadata of some damaged files (SIGSEGV, SIGFPE inside
// H5Dopen2, H5Aexists_by_name, H5T_convert; RELIABILITY.md lists the inputs). The child (fork)
// runs the whole reader and answers through a pipe: a crash of the child becomes an InputError
// naming the file, a typed error of the child (core/errors.hpp) is re-thrown as that type with
// its message. Only when the child read the file to the end does this process run the same
// reader on it (the same library on the same bytes, which the child has shown it completes;
// refused if the file's inode, size or mtime changed in between). The data never travel between
// the processes: a pipe and two copies of a 10^7-particle snapshot cost many times the read.
#pragma once
#include <functional>
#include <string>

#include "core/particles.hpp"

namespace jampack::io {

// `read` runs in the child; `path` names the file in the parent's messages. A child that has not
// answered within `time_limit` seconds is killed (HDF5 loops on some damaged files): InputError.
Snapshot read_isolated(const std::string& path, const std::function<Snapshot()>& read,
                       double time_limit);

}  // namespace jampack::io
