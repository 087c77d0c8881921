#include "sim/run_files.hpp"

#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/io/h5md_frames.hpp"
#include "core/io/output_files.hpp"
#include "sim/spatial_sort.hpp"

namespace jampack::sim {

namespace fs = std::filesystem;

RunFiles::RunFiles(const std::string& dir, const Provenance& prov, const Protocol& protocol, std::vector<std::string>& log,
                   bool append, std::function<void()> checkpoint)
    : dir_(dir), prov_(prov), protocol_(protocol), log_(log), tty_(isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()), last_checkpoint_(start_), checkpoint_(std::move(checkpoint)) {
  thermo_path_ = (fs::path(dir) / "thermo.csv").string();
  thermo_ = std::fopen(thermo_path_.c_str(), append ? "a" : "w");
  if (!thermo_) throw OutputError(fmt::format("{}: cannot be created", thermo_path_));
  if (append)
    put("# continued: " + prov.command_line + "\n");
  else
    put(prov.as_comment_lines() + thermo_header(has_shear_stage(protocol), has_pour_stage(protocol)) + "\n");
}

RunFiles::~RunFiles() {
  if (thermo_) std::fclose(thermo_);
}

void RunFiles::close() {
  if (std::fflush(thermo_) != 0 || fsync(fileno(thermo_)) != 0 || std::fclose(thermo_) != 0) {
    thermo_ = nullptr;
    throw_write_error(thermo_path_, errno, "closing");
  }
  thermo_ = nullptr;
}

void RunFiles::thermo(const ThermoRow& r) {
  put(thermo_line(r, has_shear_stage(protocol_), has_pour_stage(protocol_)) + "\n");
  ++rows_;
  if (std::fflush(thermo_) != 0) throw_write_error(thermo_path_, errno, "writing");
  progress(r);
}

void RunFiles::snapshot(const RunState& s, const ThermoRow& r) {
  Snapshot frame = s.snapshot;
  std::vector<double> mass = s.mass;
  Particles& p = frame.particles;
  permute(p, mass, id_order(p));
  io::append_h5md_frame((fs::path(dir_) / "snapshots.h5").string(), frame, prov_,
                        {{"stage", r.stage}, {"stage_step", r.step}});
  ++frames_;
}

void RunFiles::stage_done(const StageSpec& spec, const ThermoRow& r, const std::string& why) {
  log_.push_back(fmt::format("{}: {}; phi = {:.6f}, Z = {:.4f}, P = {:.6g}", spec.label, why,
                             r.phi, r.z_mean, (r.stress[0] + r.stress[1] + r.stress[2]) / 3));
  if (tty_) fmt::print(stderr, "\n");
  fmt::print(stderr, "{}\n", log_.back());
}

std::string RunFiles::audit_summary() const {
  return audit_every_ > 0 ? fmt::format("contact audit (--audit-contacts {}): {} recounts of all pairs, each equal to "
                                        "the kernel's contact count", audit_every_, audits_)
                          : std::string();
}

bool RunFiles::keep_going(const RunState& s, const ProtocolPosition& pos) {
  if (audit_every_ > 0 && pos.stage_step % audit_every_ == 0) {
    const TouchingCount t = count_touching_(s.snapshot);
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

void RunFiles::put(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), thermo_) != text.size())
    throw_write_error(thermo_path_, errno, "writing");
}

void RunFiles::progress(const ThermoRow& r) {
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

}  // namespace jampack::sim
