// jampack run CASE.toml -o DIR: the protocol of a case file (core/protocol.hpp) from its initial
// state through its stages (sim/stages.hpp), with the outputs of DIR:
//   thermo.csv   one row every [output] thermo_every steps and at the end of every stage
//                (appended as the run goes, so a long run can be followed; # provenance first)
//   final.h5     the final state with its springs (H5MD; `jampack nve` continues it)
//   final.data   the same as a LAMMPS data file (triclinic header when a stage used tri)
//   snapshots.h5 one H5MD frame per [output] snapshots step of a compress or shear stage (ids in
//                order; observables stage and stage_step per frame; a restart drops the frames
//                written after its checkpoint)
//   checkpoint.h5  everything a continued run needs (sim/checkpoint.hpp): every
//                [output] checkpoint_every_steps steps and checkpoint_every_minutes, at the end,
//                and when SIGINT/SIGTERM/SIGHUP asks the run to stop (it then ends by that signal,
//                exit status 128 + n); --restart DIR/checkpoint.h5 continues bit for bit
//   run.log      the case file, version, host, threads, the gate, why each stage stopped, wall time
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <omp.h>
#include <sstream>

#include "app/cli_checks.hpp"
#include "app/commands.hpp"
#include "app/dem_state.hpp"
#include "app/output.hpp"
#include "app/exit_codes.hpp"
#include "compare/contacts_compare.hpp"
#include "core/errors.hpp"
#include "core/io/h5md_frames.hpp"
#include "core/io/run_directory.hpp"
#include "core/io/output_files.hpp"
#include "core/io/snapshot_io.hpp"
#include "core/protocol.hpp"
#include "sim/kinetic.hpp"
#include "sim/spatial_sort.hpp"
#include "sim/checkpoint.hpp"
#include "sim/run_checks.hpp"
#include "sim/stages.hpp"

namespace jampack::app {
namespace {

namespace fs = std::filesystem;

struct RunArgs {
  std::string case_file, output_dir, restart;
  KernelOptions k;
  long audit_contacts = 0;
  bool overwrite = false;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string host_name() {
  char buf[256] = {0};
  return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
}

// Writes thermo.csv as the run goes and run.log's stage lines; progress on stderr at a terminal.
class FileObserver : public sim::RunObserver {
 public:
  // append: continue the thermo.csv of an interrupted run (already cut at the checkpoint).
  FileObserver(const std::string& dir, const Provenance& prov, const Protocol& protocol,
               std::vector<std::string>& log, bool append, std::function<void()> checkpoint)
      : dir_(dir), prov_(prov), protocol_(protocol), log_(log), tty_(isatty(STDERR_FILENO)),
        start_(std::chrono::steady_clock::now()), last_checkpoint_(start_),
        checkpoint_(std::move(checkpoint)) {
    thermo_path_ = (fs::path(dir) / "thermo.csv").string();
    thermo_ = std::fopen(thermo_path_.c_str(), append ? "a" : "w");
    if (!thermo_) throw OutputError(fmt::format("{}: cannot be created", thermo_path_));
    if (append)
      put("# continued: " + prov.command_line + "\n");
    else
      put(prov.as_comment_lines() + sim::thermo_header(has_shear_stage(protocol), has_pour_stage(protocol)) + "\n");
  }
  int signal() const { return signal_; }
  ~FileObserver() override {
    if (thermo_) std::fclose(thermo_);
  }
  void close() {
    if (std::fflush(thermo_) != 0 || fsync(fileno(thermo_)) != 0 || std::fclose(thermo_) != 0) {
      thermo_ = nullptr;
      throw_write_error(thermo_path_, errno, "closing");
    }
    thermo_ = nullptr;
  }
  // Rows and frames written so far (a continued run starts from its checkpoint's counts).
  void set_counts(std::int64_t rows, std::int64_t frames) {
    rows_ = rows;
    frames_ = frames;
  }
  std::int64_t rows() const { return rows_; }
  std::int64_t frames() const { return frames_; }
  void thermo(const sim::ThermoRow& r) override {
    put(sim::thermo_line(r, has_shear_stage(protocol_), has_pour_stage(protocol_)) + "\n");
    ++rows_;
    if (std::fflush(thermo_) != 0) throw_write_error(thermo_path_, errno, "writing");
    progress(r);
  }
  // A frame of snapshots.h5, the particles in id order (the run keeps them in cell order).
  void snapshot(const sim::RunState& s, const sim::ThermoRow& r) override {
    Snapshot frame = s.snapshot;
    std::vector<double> mass = s.mass;
    Particles& p = frame.particles;
    sim::permute(p, mass, sim::id_order(p));
    io::append_h5md_frame((fs::path(dir_) / "snapshots.h5").string(), frame, prov_,
                          {{"stage", r.stage}, {"stage_step", r.step}});
    ++frames_;
  }
  void stage_done(const StageSpec& spec, const sim::ThermoRow& r, const std::string& why) override {
    log_.push_back(fmt::format("{}: {}; phi = {:.6f}, Z = {:.4f}, P = {:.6g}", spec.label, why,
                               r.phi, r.z_mean, (r.stress[0] + r.stress[1] + r.stress[2]) / 3));
    if (tty_) fmt::print(stderr, "\n");
    fmt::print(stderr, "{}\n", log_.back());
  }
  // After every step: a checkpoint every checkpoint_every_steps steps of the run and every
  // checkpoint_every_minutes, and on a deferred signal (then the run stops).
  // --audit-contacts N: every N steps of a stage, all pairs recounted with the exact minimum image
  // against the fast kernel's contact count of the same positions (compare::count_touching_pairs).
  void set_audit(long every) { audit_every_ = every; }
  std::string audit_summary() const {
    return audit_every_ > 0 ? fmt::format("contact audit (--audit-contacts {}): {} recounts of all pairs, each equal to "
                                          "the kernel's contact count", audit_every_, audits_)
                            : std::string();
  }
  bool keep_going(const sim::RunState& s, const sim::ProtocolPosition& pos) override {
    if (audit_every_ > 0 && pos.stage_step % audit_every_ == 0) {
      const compare::TouchingPairs t = compare::count_touching_pairs(s.snapshot.box, s.snapshot.particles);
      const std::size_t kernel = s.forces.n_contacts;
      const std::size_t diff = t.touching > kernel ? t.touching - kernel : kernel - t.touching;
      if (diff > t.ambiguous) {
        log_.push_back(fmt::format("contact audit FAILED at stage {}, step {}: all pairs give {} touching, the kernel {} "
                                   "({} within 1e-12 of touching)", pos.stage + 1, pos.stage_step, t.touching, kernel,
                                   t.ambiguous));
        throw CheckFailed(log_.back());
      }
      ++audits_;
    }
    const OutputSpec& o = protocol_.output;
    const auto now = std::chrono::steady_clock::now();
    const bool by_steps = o.checkpoint_every_steps > 0 && s.snapshot.step % o.checkpoint_every_steps == 0;
    const bool by_time = o.checkpoint_every_minutes > 0 &&
                         std::chrono::duration<double>(now - last_checkpoint_).count() >= 60 * o.checkpoint_every_minutes;
    signal_ = io::deferred_signal();
    if (by_steps || by_time || signal_) {
      if (std::fflush(thermo_) != 0) throw_write_error(thermo_path_, errno, "writing");
      checkpoint_();
      last_checkpoint_ = now;
    }
    return signal_ == 0;
  }

 private:
  void put(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), thermo_) != text.size())
      throw_write_error(thermo_path_, errno, "writing");
  }
  // One line, rewritten: stage, step, phi, P/P_target, KE per particle, particle-steps/s, and an
  // ETA where one exists (a relax stage's fixed steps; a compress stage only has its max_steps).
  void progress(const sim::ThermoRow& r) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double dt = std::chrono::duration<double>(now - last_progress_).count();
    const StageSpec& spec = protocol_.stages[r.stage - 1];
    const double rate = dt > 0 && r.step > last_step_ && r.stage == last_stage_
                            ? static_cast<double>(r.step - last_step_) / dt : 0.0;
    last_progress_ = now;
    last_step_ = r.step;
    last_stage_ = r.stage;
    const double p = (r.stress[0] + r.stress[1] + r.stress[2]) / 3;
    std::string extra = spec.kind == StageKind::compress ? fmt::format(", P/P_target {:.4g}", p / spec.pressure)
                        : spec.kind == StageKind::shear  ? fmt::format(", strain {:.4g}", r.strain)
                                                         : "";
    if (rate > 0) {
      extra += fmt::format(", {:.3g} particle-steps/s", rate * n_);
      if (spec.kind != StageKind::compress)
        extra += fmt::format(", stage ETA {:.0f} s", static_cast<double>(spec.steps - r.step) / rate);
      else
        extra += fmt::format(", at most {:.0f} s more", static_cast<double>(spec.max_steps - r.step) / rate);
    }
    fmt::print(stderr, "\r[{}] step {} phi {:.5f}{}, KE/N {:.3e}, {:.0f} s   ", spec.label, r.step,
               r.phi, extra, r.ke_trans, seconds);
  }
  std::string dir_, thermo_path_;
  Provenance prov_;
  const Protocol& protocol_;
  std::vector<std::string>& log_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_checkpoint_, last_progress_ = start_;
  std::int64_t last_step_ = 0;
  int last_stage_ = 0;
  double n_ = 0;  // particles
 public:
  void set_particles(std::size_t n) { n_ = static_cast<double>(n); }
 private:
  std::function<void()> checkpoint_;
  int signal_ = 0;
  std::FILE* thermo_ = nullptr;
  long audit_every_ = 0, audits_ = 0;
  std::int64_t rows_ = 0, frames_ = 0;
};

// The lines of an earlier run.log before its case-file copy.
std::vector<std::string> earlier_log(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line) && line != "---- case file ----";) lines.push_back(line);
  return lines;
}

void write_log(const fs::path& dir, std::vector<std::string> log, const std::string& case_file) {
  log.push_back("---- case file ----");
  log.push_back(read_text(case_file));
  write_text_file_atomically((dir / "run.log").string(), fmt::format("{}\n", fmt::join(log, "\n")));
}

// A continuation must be the run its checkpoint belongs to: the same case text (and [initial]
// file), N, a stage still to run, and the thermo.csv and snapshots.h5 that run wrote. Returns the
// thermo.csv text to keep (written back once the gate has passed).
std::string check_continuation(const RunArgs& a, const Protocol& protocol, const sim::RunState& state,
                               const sim::ProtocolPosition& position, const io::RunIdentity& id,
                               const std::string& case_text) {
  const fs::path dir(a.output_dir);
  const std::int64_t n = static_cast<std::int64_t>(state.snapshot.particles.size());
  if (n != id.particles)
    throw InputError(fmt::format("--restart {}: holds {} particles where its run had {}; the checkpoint is damaged",
                                 a.restart, n, id.particles));
  if (protocol.initial.kind == InitialSpec::Kind::random && protocol.initial.n != n)
    throw InputError(fmt::format("--restart {}: its run has N = {} particles, but {} asks for [initial] n = {}; "
                                 "continue it with the case file it was run with",
                                 a.restart, n, a.case_file, protocol.initial.n));
  if (case_text != id.case_text)
    throw InputError(fmt::format("--restart {}: its run was made from another case text than {} now holds ({}); "
                                 "continue it with the case file it was run with, or start a fresh run",
                                 a.restart, a.case_file, io::case_difference(id.case_text, case_text)));
  if (protocol.initial.kind == InitialSpec::Kind::file && fs::exists(protocol.initial.file) &&
      !id.initial_checksum.empty() && file_checksum(protocol.initial.file) != id.initial_checksum)
    throw InputError(fmt::format("--restart {}: the [initial] file {} has changed since its run started ({}, now "
                                 "{})", a.restart, protocol.initial.file, id.initial_checksum,
                                 file_checksum(protocol.initial.file)));
  if (position.stage >= static_cast<int>(protocol.stages.size()))
    throw InputError(fmt::format("--restart {}: its run is complete (all {} stages done; final.h5 and final.data "
                                 "hold its end); nothing to continue",
                                 a.restart, protocol.stages.size()));
  std::string kept = io::thermo_through((dir / "thermo.csv").string(), position.stage + 1, position.stage_step, id);
  io::check_frames_through((dir / "snapshots.h5").string(), state.snapshot.step, id);
  return kept;
}

void run_protocol_command(const RunArgs& a, Provenance prov) {
  const Protocol protocol = read_protocol(a.case_file);
  const std::string case_text = read_text(a.case_file);
  const fs::path dir(a.output_dir);
  io::make_output_directory(a.output_dir, "-o");
  const io::DirectoryLock lock(a.output_dir, "-o");  // one run per directory at a time
  for (const std::string& name : io::run_file_names()) {
    io::check_output_location((dir / name).string(), "-o");
    io::check_output_location((dir / (name + ".tmp")).string(), "-o");
  }
  const bool restart = !a.restart.empty();
  // A fresh run into a directory holding an earlier run: refused, or (--overwrite) that run is
  // removed once every check below has passed.
  const std::vector<std::string> earlier = restart ? std::vector<std::string>{} : io::existing_run_files(a.output_dir);
  if (!a.overwrite) io::refuse_occupied_directory(a.output_dir, earlier);
  const int threads = a.k.threads > 0 ? a.k.threads : omp_get_max_threads();
  omp_set_num_threads(threads);
  const Scene& scene = protocol.scene;
  const double skin = a.k.skin > 0 ? a.k.skin : 0.1 * scene.particles.diameter;
  std::string initial_text, input;
  sim::RunState state;
  sim::ProtocolPosition position;
  io::RunIdentity identity;
  std::vector<std::string> log;
  std::string thermo_kept;
  if (restart) {
    state.snapshot = io::read_snapshot(a.restart);
    state.snapshot.triclinic_box = has_triclinic_stage(protocol);  // an H5MD file keeps no such flag
    const std::string scene_now = describe_scene(scene);
    if (state.snapshot.scene_parameters != scene_now)
      throw InputError(fmt::format("--restart {}: it was written under another scene than {}'s "
                                   "([interaction], [particles], [run] dt differ)",
                                   a.restart, a.case_file));
    state.mass = sphere_masses(state.snapshot.particles, scene.particles.density);
    sim::unpack_checkpoint(state.snapshot, a.restart, position, state.forces, identity);
    thermo_kept = check_continuation(a, protocol, state, position, identity, case_text);
    prov.set_input(a.restart);
    log = earlier_log((dir / "run.log").string());
    log.push_back(fmt::format("---- continued from {} at stage {}, step {} of the stage ({} steps "
                              "in all): {} threads ----", a.restart, position.stage + 1,
                              position.stage_step, state.snapshot.step, threads));
  } else {
    state = make_initial_state(protocol, a.case_file, initial_text, input);
    if (!input.empty()) prov.set_input(input);
    identity.case_text = case_text;
    identity.case_checksum = text_checksum(case_text);
    identity.initial_checksum = input.empty() ? std::string() : file_checksum(input);
    identity.particles = static_cast<std::int64_t>(state.snapshot.particles.size());
    log.push_back(fmt::format("jampack {} run, host {}, {} threads, kernel {}", prov.version,
                              host_name(), threads, a.k.kernel));
    log.push_back("command: " + prov.command_line);
    log.push_back(fmt::format("case file: {} ({})", a.case_file, identity.case_checksum));
    log.push_back("initial state: " + initial_text);
    // The particles come in the file's order; sim::Run puts them in its canonical order.
  }
  sim::check_run_feasible(protocol, state.snapshot, state.mass, skin, a.k.kernel == "fast", a.k.max_overlap, a.case_file);
  const sim::SceneLaw law(scene);
  if (a.k.kernel == "fast" && !a.k.no_check) {
    // The gate, on a sample of this scene, before the fast kernel touches the real packing.
    io::set_signal_message(fmt::format(
        "jampack run: interrupted during the contact-kernel check, before the run began: no checkpoint "
        "exists yet{}\n", restart ? fmt::format(" beyond {}", a.restart) : std::string(" and -o ") + a.output_dir +
                                                                           " is as it was"));
    try {
      const compare::ContactTolerances& tol = a.k.check_tolerances;
      // A case with a shear stage: the gate also shears the sample as its first shear stage does.
      const auto shear_stage = std::find_if(protocol.stages.begin(), protocol.stages.end(),
                                            [](const StageSpec& s) { return s.kind == StageKind::shear; });
      const StageSpec* shear = shear_stage == protocol.stages.end() ? nullptr : &*shear_stage;
      const auto k = compare::check_contact_kernel(law, scene.particles, scene.dt, 300, 1000, threads, true, tol, shear);
      std::string sheared;
      if (k.sheared_box_checked)
        sheared = fmt::format("; and 1000 steps of fix deform {} remap {} to strain {:.2g} ({} flip{}): |dx| <= "
                              "{:.2g}, |dH| <= {:.2g}",
                              name_of(shear->plane), shear->remap == ShearRemap::x ? "x" : "v",
                              k.sheared_box.strain, k.sheared_box.flips, k.sheared_box.flips == 1 ? "" : "s",
                              k.sheared_box.position_error, k.sheared_box.box_error);
      if (k.moving_box_checked)
        log.push_back(fmt::format("contact-kernel check (300 spheres of this scene, 1000 steps; and 1000 "
                                  "steps under nph tri, |dV/V| = {:.2g}): passed; same contacts, |dF| <= "
                                  "{:.2g}, |dx| <= {:.2g} diameters, moving box |dx| <= {:.2g}, |dH| <= {:.2g}{} "
                                  "(tolerances: force {:.3g}, trajectory {:.3g})",
                                  k.moving_box.volume_change, k.forces.force_error,
                                  k.trajectory.position_error, k.moving_box.position_error,
                                  k.moving_box.box_error, sheared, tol.force, tol.trajectory));
      else  // (a bed between walls: no barostat runs on it)
        log.push_back(fmt::format("contact-kernel check (300 spheres of this scene between its walls, 1000 steps): "
                                  "passed; same contacts, |dF| <= {:.2g}, |dx| <= {:.2g} diameters (tolerances: force "
                                  "{:.3g}, trajectory {:.3g})",
                                  k.forces.force_error, k.trajectory.position_error, tol.force, tol.trajectory));
    } catch (const CheckFailed& e) {
      io::set_signal_message("");
      // Only run.log is written (a continued run keeps its earlier lines), and only where it
      // belongs to this run: a directory holding an earlier run (--overwrite) is left as it was.
      log.push_back(fmt::format("contact-kernel check FAILED: {}", e.what()));
      if (earlier.empty()) write_log(dir, log, a.case_file);
      throw;
    }
    io::set_signal_message("");
    fmt::print(stderr, "{}\n", log.back());
  } else {
    log.push_back(a.k.kernel == "fast" ? "contact-kernel check skipped (--no-check)"
                                     : "reference kernel: no check needed");
  }
  prov.extra.push_back(fmt::format("case: {} ({})", a.case_file, identity.case_checksum));
  // The files of the directory change only once every check has passed.
  if (restart) {  // the rows and frames written after the checkpoint are written again
    write_text_file_atomically((dir / "thermo.csv").string(), thermo_kept);
    if (const fs::path frames = dir / "snapshots.h5"; fs::exists(frames))
      io::truncate_h5md_frames(frames.string(), state.snapshot.step);
  } else {
    if (!earlier.empty()) log.push_back(fmt::format("--overwrite: removed the earlier run's {}", fmt::join(earlier, ", ")));
    io::remove_run_files(a.output_dir);  // (--overwrite) the earlier run, whole
  }
  const auto t0 = std::chrono::steady_clock::now();
  // (a pour's spheres arrive later: the spatial sort's cells from the largest diameter of the scene)
  const double max_radius = has_pour_stage(protocol) ? 0.5 * scene.particles.diameter * (1 + scene.particles.polydispersity) : 0.0;
  sim::Run run(law, scene.dt, a.k.kernel, skin, threads, state, max_radius);
  const std::string checkpoint_path = (dir / "checkpoint.h5").string();
  // The checkpoint: the state in the run's particle order (the order the list was built in).
  FileObserver* counts = nullptr;  // the observer below, which counts the rows and frames written
  auto write_checkpoint = [&] {
    run.store_springs();
    identity.thermo_rows = counts->rows();
    identity.frames = counts->frames();
    identity.particles = static_cast<std::int64_t>(state.snapshot.particles.size());  // (a pour adds)
    sim::pack_checkpoint(position, state, run.list_box(), identity);
    Provenance p = prov;
    p.extra.push_back(fmt::format("checkpoint: stage {}, step {} of the stage, {} steps in all",
                                  position.stage + 1, position.stage_step, state.snapshot.step));
    io::write_snapshot(checkpoint_path, io::Format::h5md, state.snapshot, p);
    state.snapshot.run_state.clear();
    write_log(dir, log, a.case_file);
  };
  io::install_deferred_signals();
  FileObserver observer(dir.string(), prov, protocol, log, restart, write_checkpoint);
  counts = &observer;
  observer.set_counts(identity.thermo_rows, identity.frames);
  observer.set_particles(state.snapshot.particles.size());
  observer.set_audit(a.audit_contacts);
  sim::ProtocolResult result;
  try {
    result = sim::run_protocol(protocol, run, position, observer, a.k.max_overlap);
  } catch (const InputError& e) {  // a stage the state does not fit: name the case file
    throw InputError(fmt::format("{}: {}", a.case_file, e.what()));
  } catch (const sim::StageBlocked& e) {  // the state is whole: keep it before stopping
    observer.close();
    write_checkpoint();
    log.push_back(fmt::format("stopped at stage {}, step {} of the stage: {}; checkpoint {} written",
                              position.stage + 1, position.stage_step, e.what(), checkpoint_path));
    write_log(dir, log, a.case_file);
    throw NumericalError(fmt::format("{}: {} (checkpoint {} written)", a.case_file, e.what(), checkpoint_path));
  }
  observer.close();
  if (!result.completed) {
    log.push_back(fmt::format("stopped by signal {} at stage {}, step {} of the stage; checkpoint "
                              "{} written: continue with --restart {}",
                              observer.signal(), position.stage + 1, position.stage_step,
                              checkpoint_path, checkpoint_path));
    write_log(dir, log, a.case_file);
    fmt::print(stderr, "\n{}\n", log.back());
    io::end_by_signal(observer.signal());
  }
  write_checkpoint();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.store_springs();
  const std::string kernel = run.kernel_description();
  const std::size_t builds = run.list_builds();
  run.release_kernel();
  const sim::ThermoRow last = sim::thermo_row(state, static_cast<int>(protocol.stages.size()),
                                              position.stage_step, protocol.output.rattler_min_contacts);
  // The final files in id order (the run re-orders particles by cell; springs are keyed by id).
  Particles& p = state.snapshot.particles;
  sim::permute(state.snapshot, state.mass, sim::id_order(p));
  prov.extra.push_back(fmt::format("run: {} steps, {} stages, kernel {}", result.steps,
                                   protocol.stages.size(), kernel));
  io::write_snapshot((dir / "final.h5").string(), io::Format::h5md, state.snapshot, prov);
  Snapshot plain = state.snapshot;  // a data file keeps no springs
  plain.contact_history.clear();
  plain.wall_history.clear();
  plain.list_reference_position.clear();
  io::write_snapshot((dir / "final.data").string(), io::Format::lammps_data, plain, prov);
  const double P = (last.stress[0] + last.stress[1] + last.stress[2]) / 3;
  log.push_back(fmt::format("final: N = {}, phi = {:.6f}, Z = {:.4f}, Z non-rattler = {:.4f}, "
                            "rattlers {:.4f}, P = {:.6g}, KE_trans/N = {:.3e}",
                            p.size(), last.phi, last.z_mean, last.z_nonrattler,
                            last.rattler_fraction, P, last.ke_trans));
  if (const std::string audit = observer.audit_summary(); !audit.empty()) log.push_back(audit);
  if (a.k.kernel == "fast")  // this process's builds (a continued run counts from its restart)
    log.push_back(fmt::format("neighbour list: {} builds in {} steps", builds, result.steps));
  log.push_back(fmt::format("wall time {:.3f} s, {} steps, {:.4g} particle-steps/s", seconds,
                            result.steps, seconds > 0 ? p.size() * static_cast<double>(result.steps) / seconds : 0.0));
  write_log(dir, log, a.case_file);
  fmt::print("jampack run: N={} stages={} steps={} phi={:.6f} Z={:.4f} P={:.6g} wall={:.2f} s\n",
             p.size(), protocol.stages.size(), result.steps, last.phi, last.z_mean, P, seconds);
}

}  // namespace

void add_run_command(CLI::App& app, const Provenance& provenance) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* c = app.add_subcommand(
      "run",
      "Makes a packing: the initial state and the stages of a case file (relax: viscous overlap\n"
      "removal at constant volume; compress: LAMMPS fix nph/sphere or press/berendsen to a\n"
      "target pressure until the kinetic energy and the stress deviation are below tolerance;\n"
      "shear: LAMMPS fix deform of one tilt at a constant rate, at constant volume or normal stress).\n"
      "Writes DIR/thermo.csv, final.h5, final.data, run.log, checkpoint.h5 (continue with\n"
      "--restart; SIGINT/SIGTERM write it and exit 128 + signal) and snapshots.h5 ([output]\n"
      "snapshots). Before the fast kernel is used it is checked against the reference on 300\n"
      "spheres of the same scene (skip with --no-check; a failed check exits 5).");
  c->add_option("case", args->case_file, "case file (TOML) with [initial] and [[stage]] tables")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("-o,--output", args->output_dir, "output directory (created if missing)")->required();
  add_kernel_options(c, args->k, "stop a compress stage if an overlap exceeds this fraction of the smaller radius");
  c->add_option("--audit-contacts", args->audit_contacts,
                "every N steps, recount the touching pairs of the whole packing over all pairs (O(N^2)) and stop with\n"
                "exit 5 if the kernel's count differs (an audit of the neighbour list; default 0: off)")
      ->check(integer_in(0, std::numeric_limits<int>::max()));
  CLI::Option* overwrite = c->add_flag("--overwrite", args->overwrite,
              "replace an earlier run in -o DIR (its files are removed once this run has passed its checks;\n"
              "without it a fresh run into a directory holding a run is refused)");
  c->add_option("--restart", args->restart,
                "continue the run of -o DIR from its checkpoint (DIR/checkpoint.h5), bit for bit")
      ->check(CLI::ExistingFile)
      ->excludes(overwrite);
  c->callback([args, provenance] { run_protocol_command(*args, provenance); });
}

}  // namespace jampack::app
