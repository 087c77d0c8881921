// Multi-frame H5MD trajectories grown one frame at a time (jampack run's snapshots.h5).
//
// The first frame is written as write_h5md writes a snapshot (core/io/h5md.hpp: every element
// time-dependent, value [frames][...], step and time owned by position and hard-linked by the
// others); each further frame adds one sample to every element's value and to position's step and
// time. Frames carry particle data only (no springs, no run state: those belong to final.h5 and
// checkpoint.h5), and all frames of a file have the same N and the same elements.
//
// Observables (H5MD 1.1, "Observables"): /observables/<name>/value [frames] int64, step and time
// hard-linked to position's, one integer per frame per name (jampack run: stage, stage_step).
//
// Every change is complete or absent: the file is loaded into memory (HDF5's core driver), the
// frame added there, and the new image written to PATH.tmp and renamed onto PATH. A full disk or a
// kill -9 leaves the previous file as it was. The price: the whole trajectory is read and written
// for each frame (a handful of snapshots per run; frames * N * ~120 bytes).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/io/snapshot_io.hpp"
#include "core/provenance.hpp"

namespace jampack::io {

using FrameObservables = std::vector<std::pair<std::string, std::int64_t>>;

// Adds `frame` (its step and time as the frame's) to the H5MD trajectory `path`, creating it
// (with `provenance`) if absent. The frame's particles must be in the same order as the earlier
// frames' (jampack writes them sorted by id). InputError if the file is not such a trajectory or
// the frame does not fit it (N, elements, observables, a step not after the last frame's);
// OutputError/ResourceError if writing fails.
void append_h5md_frame(const std::string& path, const Snapshot& frame, const Provenance& provenance,
                       const FrameObservables& observables);

// Keeps the frames of the trajectory `path` whose step is at most `last_step` (a restarted run
// drops what its interrupted run wrote after the checkpoint); removes the file if none remain.
// Returns the number of frames kept.
std::size_t truncate_h5md_frames(const std::string& path, std::int64_t last_step);
// The number of frames of `path` whose step is at most `last_step`; the file is not changed.
std::size_t count_h5md_frames_through(const std::string& path, std::int64_t last_step);

}  // namespace jampack::io
