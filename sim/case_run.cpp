#include "sim/case_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <omp.h>
#include <sstream>

#include "core/errors.hpp"
#include "core/memory.hpp"
#include "core/io/h5md_frames.hpp"
#include "core/io/output_files.hpp"
#include "core/io/run_directory.hpp"
#include "core/io/snapshot_io.hpp"
#include "sim/checkpoint.hpp"
#include "sim/dem_state.hpp"
#include "sim/kinetic.hpp"
#include "sim/run_checks.hpp"
#include "sim/spatial_sort.hpp"
#include "sim/stages.hpp"

namespace jampack::sim {
namespace {

namespace fs = std::filesystem;

std::string host_name() {
  char buf[256] = {0};
  return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
}

// The lines of an earlier run.log before its case-file copy.
std::vector<std::string> earlier_log(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line) && line != "---- case file ----";) lines.push_back(line);
  return lines;
}

// run.log: the run's lines, then the case text it ran (as read at its start).
void write_log(const fs::path& dir, std::vector<std::string> log, const std::string& case_text) {
  log.push_back("---- case file ----");
  log.push_back(case_text);
  io::write_text_file_atomically((dir / "run.log").string(), fmt::format("{}\n", fmt::join(log, "\n")));
}

// A continuation must be the run its checkpoint belongs to: the same case text (and [initial]
// file), N, a stage still to run, and the thermo.csv and snapshots.h5 that run wrote. Returns the
// thermo.csv text to keep (written back once the gate has passed).
std::string check_continuation(const CaseRunOptions& a, const Protocol& protocol, const RunState& state,
                               const ProtocolPosition& position, const io::RunIdentity& id,
                               const std::string& case_text) {
  const fs::path dir(a.output_dir);
  const std::int64_t n = static_cast<std::int64_t>(state.snapshot.particles.size());
  if (n != id.particles)
    throw InputError(fmt::format("{} {}: holds {} particles where its run had {}; the checkpoint is damaged",
                                 a.restart_name, a.restart, n, id.particles));
  if (protocol.initial.kind == InitialSpec::Kind::random && protocol.initial.n != n)
    throw InputError(fmt::format("{} {}: its run has N = {} particles, but {} asks for [initial] n = {}; "
                                 "continue it with the case file it was run with",
                                 a.restart_name, a.restart, n, a.case_file, protocol.initial.n));
  if (case_text != id.case_text)
    throw InputError(fmt::format("{} {}: its run was made from another case text than {} now holds ({}); "
                                 "continue it with the case file it was run with, or start a fresh run",
                                 a.restart_name, a.restart, a.case_file, io::case_difference(id.case_text, case_text)));
  if (protocol.initial.kind == InitialSpec::Kind::file && fs::exists(protocol.initial.file) &&
      !id.initial_checksum.empty() && file_checksum(protocol.initial.file) != id.initial_checksum)
    throw InputError(fmt::format("{} {}: the [initial] file {} has changed since its run started ({}, now "
                                 "{})", a.restart_name, a.restart, protocol.initial.file, id.initial_checksum,
                                 file_checksum(protocol.initial.file)));
  if (position.stage >= static_cast<int>(protocol.stages.size()))
    throw InputError(fmt::format("{} {}: its run is complete (all {} stages done; final.h5 and final.data "
                                 "hold its end); nothing to continue",
                                 a.restart_name, a.restart, protocol.stages.size()));
  std::string kept = io::thermo_through((dir / "thermo.csv").string(), position.stage + 1, position.stage_step, id);
  io::check_frames_through((dir / "snapshots.h5").string(), state.snapshot.step, id);
  return kept;
}

}  // namespace

CaseRunResult run_case(const CaseRunOptions& a, const CaseRunChecks& checks, Provenance prov) {
  const Protocol protocol = read_protocol(a.case_file);
  const std::string& case_text = protocol.case_text;
  const fs::path dir(a.output_dir);
  io::make_output_directory(a.output_dir, a.output_name);
  const io::DirectoryLock lock(a.output_dir, a.output_name);  // one run per directory at a time
  for (const std::string& name : io::run_file_names()) {
    io::check_output_location((dir / name).string(), a.output_name);
    io::check_output_location((dir / (name + ".tmp")).string(), a.output_name);
  }
  const bool restart = !a.restart.empty();
  if (restart && a.overwrite)
    throw InputError(fmt::format("{} and {}: a continued run keeps its directory's files; give one of them",
                                 a.restart_name, a.overwrite_name));
  // A fresh run into a directory holding an earlier run: refused, or (--overwrite) that run is
  // removed once every check below has passed.
  const std::vector<std::string> earlier = restart ? std::vector<std::string>{} : io::existing_run_files(a.output_dir);
  if (!a.overwrite) io::refuse_occupied_directory(a.output_dir, earlier, {a.output_name, a.restart_name, a.overwrite_name});
  const int threads = threads_or_all(a.threads);
  omp_set_num_threads(threads);
  const Scene& scene = protocol.scene;
  const double skin = list_skin(a.skin, scene.particles);
  std::string initial_text, input;
  RunState state;
  ProtocolPosition position;
  io::RunIdentity identity;
  std::vector<std::string> log;
  std::string thermo_kept;
  if (restart) {
    state.snapshot = io::read_snapshot(a.restart);
    state.snapshot.triclinic_box = has_triclinic_stage(protocol);  // an H5MD file keeps no such flag
    check_same_scene(state.snapshot.scene_parameters, scene, a.restart_name + " " + a.restart, a.case_file,
                     "continue it with the case file it was run with, or start a fresh run");
    state.mass = sphere_masses(state.snapshot.particles, scene.particles.density);
    unpack_checkpoint(state.snapshot, a.restart, position, state.forces, identity);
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
                              host_name(), threads, a.kernel));
    log.push_back("command: " + prov.command_line);
    log.push_back(fmt::format("case file: {} ({})", a.case_file, identity.case_checksum));
    log.push_back("initial state: " + initial_text);
    // The particles come in the file's order; sim::Run puts them in its canonical order.
  }
  check_run_feasible(protocol, state.snapshot, state.mass, skin, a.kernel == "fast", a.max_overlap, a.case_file);
  const SceneLaw law(scene);
  if (a.kernel == "fast" && a.check) {
    // The gate, on a sample of this scene, before the fast kernel touches the real packing.
    io::set_signal_message(fmt::format(
        "jampack run: interrupted during the contact-kernel check, before the run began: no checkpoint "
        "exists yet{}\n", restart ? fmt::format(" beyond {}", a.restart) : std::string(" and -o ") + a.output_dir +
                                                                           " is as it was"));
    try {
      log.push_back(checks.gate(law, protocol, threads));
    } catch (const CheckFailed& e) {
      io::set_signal_message("");
      // Only run.log is written (a continued run keeps its earlier lines), and only where it
      // belongs to this run: a directory holding an earlier run (--overwrite) is left as it was.
      log.push_back(fmt::format("contact-kernel check FAILED: {}", e.what()));
      if (earlier.empty()) write_log(dir, log, case_text);
      throw;
    }
    io::set_signal_message("");
    fmt::print(stderr, "{}\n", log.back());
  } else {
    log.push_back(a.kernel == "fast" ? "contact-kernel check skipped (--no-check)"
                                     : "reference kernel: no check needed");
  }
  prov.extra.push_back(fmt::format("case: {} ({})", a.case_file, identity.case_checksum));
  // The files of the directory change only once every check has passed.
  if (restart) {  // the rows and frames written after the checkpoint are written again
    io::write_text_file_atomically((dir / "thermo.csv").string(), thermo_kept);
    if (const fs::path frames = dir / "snapshots.h5"; fs::exists(frames))
      io::truncate_h5md_frames(frames.string(), state.snapshot.step);
  } else {
    if (!earlier.empty()) log.push_back(fmt::format("--overwrite: removed the earlier run's {}", fmt::join(earlier, ", ")));
    io::remove_run_files(a.output_dir);  // (--overwrite) the earlier run, whole
  }
  const auto t0 = std::chrono::steady_clock::now();
  // (a pour's spheres arrive later: the spatial sort's cells from the largest diameter of the scene)
  const double max_radius = has_pour_stage(protocol) ? 0.5 * scene.particles.diameter * (1 + scene.particles.polydispersity) : 0.0;
  Run run(law, scene.dt, a.kernel, skin, threads, state, max_radius);
  const std::string checkpoint_path = (dir / "checkpoint.h5").string();
  // The checkpoint: the state in the run's particle order (the order the list was built in).
  RunFiles* counts = nullptr;  // the observer below, which counts the rows and frames written
  auto write_checkpoint = [&] {
    run.store_springs();
    identity.thermo_rows = counts->rows();
    identity.frames = counts->frames();
    identity.particles = static_cast<std::int64_t>(state.snapshot.particles.size());  // (a pour adds)
    pack_checkpoint(position, state, run.list_box(), identity);
    Provenance p = prov;
    p.extra.push_back(fmt::format("checkpoint: stage {}, step {} of the stage, {} steps in all",
                                  position.stage + 1, position.stage_step, state.snapshot.step));
    io::write_snapshot(checkpoint_path, io::Format::h5md, state.snapshot, p);
    state.snapshot.run_state.clear();
    write_log(dir, log, case_text);
  };
  io::install_deferred_signals();
  RunFiles observer(dir.string(), prov, protocol, log, restart, write_checkpoint);
  counts = &observer;
  observer.set_counts(identity.thermo_rows, identity.frames);
  observer.set_particles(state.snapshot.particles.size());
  observer.set_audit(a.audit_contacts, checks.count_touching);
  ProtocolResult result;
  try {
    result = run_protocol(protocol, run, position, observer, a.max_overlap);
  } catch (const InputError& e) {  // a stage the state does not fit: name the case file
    throw InputError(fmt::format("{}: {}", a.case_file, e.what()));
  } catch (const StageBlocked& e) {  // the state is whole: keep it before stopping
    observer.close();
    write_checkpoint();
    log.push_back(fmt::format("stopped at stage {}, step {} of the stage: {}; checkpoint {} written",
                              position.stage + 1, position.stage_step, e.what(), checkpoint_path));
    write_log(dir, log, case_text);
    throw NumericalError(fmt::format("{}: {} (checkpoint {} written)", a.case_file, e.what(), checkpoint_path));
  }
  observer.close();
  if (!result.completed) {
    log.push_back(fmt::format("stopped by signal {} at stage {}, step {} of the stage; checkpoint "
                              "{} written: continue with --restart {}",
                              observer.signal(), position.stage + 1, position.stage_step,
                              checkpoint_path, checkpoint_path));
    write_log(dir, log, case_text);
    fmt::print(stderr, "\n{}\n", log.back());
    CaseRunResult stopped;
    stopped.signal = observer.signal();
    stopped.checkpoint = checkpoint_path;
    stopped.particles = state.snapshot.particles.size();
    stopped.stages = protocol.stages.size();
    stopped.steps = result.steps;
    return stopped;
  }
  write_checkpoint();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.store_springs();
  const std::string kernel = run.kernel_description();
  const std::size_t builds = run.list_builds();
  run.release_kernel();
  const ThermoRow last = thermo_row(state, static_cast<int>(protocol.stages.size()),
                                              position.stage_step, protocol.output.rattler_min_contacts);
  // The final files in id order (the run re-orders particles by cell; springs are keyed by id).
  Particles& p = state.snapshot.particles;
  permute(state.snapshot, state.mass, id_order(p));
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
  if (a.kernel == "fast")  // this process's builds (a continued run counts from its restart)
    log.push_back(fmt::format("neighbour list: {} builds in {} steps", builds, result.steps));
  log.push_back(fmt::format("wall time {:.3f} s, {} steps, {:.4g} particle-steps/s", seconds,
                            result.steps, seconds > 0 ? p.size() * static_cast<double>(result.steps) / seconds : 0.0));
  write_log(dir, log, case_text);
  CaseRunResult done;
  done.completed = true;
  done.particles = p.size();
  done.stages = protocol.stages.size();
  done.steps = result.steps;
  done.phi = last.phi;
  done.z = last.z_mean;
  done.pressure = P;
  done.seconds = seconds;
  done.checkpoint = checkpoint_path;
  return done;
}

}  // namespace jampack::sim
