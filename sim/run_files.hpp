// The files of a `jampack run` directory as the run writes them (an observer of run_protocol,
// sim/stages.hpp):
//   thermo.csv   one row every [output] thermo_every steps and at the end of every stage
//                (appended as the run goes, so a long run can be followed; # provenance first)
//   snapshots.h5 one H5MD frame per [output] snapshots step (particles in id order; observables
//                stage and stage_step per frame)
//   run.log      the stage lines (`log`), written with the checkpoint
// and the checkpoint's cadence: every [output] checkpoint_every_steps steps and
// checkpoint_every_minutes, and on a deferred signal (SIGINT/SIGTERM/SIGHUP; the run then stops).
// An optional contact audit recounts the touching pairs of the whole packing every N steps of a
// stage against the kernel's contact count (CheckFailed if they differ beyond the pairs within
// rounding of touching). Progress is one rewritten line on stderr when stderr is a terminal.
#pragma once
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/protocol.hpp"
#include "core/provenance.hpp"
#include "sim/stages.hpp"

namespace jampack::sim {

// All pairs' touching count of a state: those touching, and those within rounding of touching
// (compare::count_touching_pairs, handed in: sim/ does not include compare/).
struct TouchingCount {
  std::size_t touching = 0, ambiguous = 0;
};
using CountTouching = std::function<TouchingCount(const Snapshot&)>;

// Writes thermo.csv as the run goes and run.log's stage lines; progress on stderr at a terminal.
class RunFiles : public RunObserver {
 public:
  // append: continue the thermo.csv of an interrupted run (already cut at the checkpoint).
  // `checkpoint` writes the checkpoint (and run.log) when the cadence or a signal asks for one.
  RunFiles(const std::string& dir, const Provenance& prov, const Protocol& protocol, std::vector<std::string>& log,
           bool append, std::function<void()> checkpoint);
  ~RunFiles() override;
  RunFiles(const RunFiles&) = delete;
  RunFiles& operator=(const RunFiles&) = delete;
  int signal() const { return signal_; }  // the deferred signal that stopped the run, 0 if none
  void close();                           // flush, fsync and close thermo.csv (errors thrown)
  // Rows and frames written so far (a continued run starts from its checkpoint's counts).
  void set_counts(std::int64_t rows, std::int64_t frames) {
    rows_ = rows;
    frames_ = frames;
  }
  std::int64_t rows() const { return rows_; }
  std::int64_t frames() const { return frames_; }
  void set_particles(std::size_t n) { n_ = static_cast<double>(n); }
  // Every `every` steps of a stage (0: never), all pairs recounted by `count` with the exact
  // minimum image against the fast kernel's contact count of the same positions.
  void set_audit(long every, CountTouching count) {
    audit_every_ = every;
    count_touching_ = std::move(count);
  }
  std::string audit_summary() const;  // run.log's line on the audits (empty without)

  void thermo(const ThermoRow& r) override;
  // A frame of snapshots.h5, the particles in id order (the run keeps them in cell order).
  void snapshot(const RunState& s, const ThermoRow& r) override;
  void stage_done(const StageSpec& spec, const ThermoRow& r, const std::string& why) override;
  // After every step: the audit, then a checkpoint every checkpoint_every_steps steps of the run
  // and every checkpoint_every_minutes, and on a deferred signal (then the run stops).
  bool keep_going(const RunState& s, const ProtocolPosition& pos) override;

 private:
  void put(const std::string& text);
  // One line, rewritten: stage, step, phi, P/P_target, KE per particle, particle-steps/s, and an
  // ETA where one exists (a relax stage's fixed steps; a compress stage only has its max_steps).
  void progress(const ThermoRow& r);

  std::string dir_, thermo_path_;
  Provenance prov_;
  const Protocol& protocol_;
  std::vector<std::string>& log_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_checkpoint_, last_progress_ = start_;
  std::int64_t last_step_ = 0;
  int last_stage_ = 0;
  double n_ = 0;  // particles
  std::function<void()> checkpoint_;
  int signal_ = 0;
  std::FILE* thermo_ = nullptr;
  long audit_every_ = 0, audits_ = 0;
  CountTouching count_touching_;
  std::int64_t rows_ = 0, frames_ = 0;
};

}  // namespace jampack::sim
