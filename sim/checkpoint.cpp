#include "sim/checkpoint.hpp"

#include <cmath>
#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/provenance.hpp"

namespace jampack::sim {

namespace {

template <std::size_t N>
std::vector<double> as_vector(const std::array<double, N>& a) {
  return std::vector<double>(a.begin(), a.end());
}

}  // namespace

void pack_checkpoint(const ProtocolPosition& pos, RunState& state, const std::vector<double>& list_box,
                     const io::RunIdentity& id) {
  auto& m = state.snapshot.run_state;
  m.clear();
  state.snapshot.run_case = id.case_text;
  state.snapshot.run_initial = id.initial_checksum;
  m["identity"] = {static_cast<double>(id.particles), static_cast<double>(id.thermo_rows),
                   static_cast<double>(id.frames)};
  // Integers are exact in a double up to 2^53 (9e15 steps).
  m["position"] = {static_cast<double>(pos.stage), static_cast<double>(pos.stage_step),
                   pos.stage_start_time, pos.stage_started ? 1.0 : 0.0};
  const ContactForces& f = state.forces;
  m["virial"] = std::vector<double>(f.virial.data(), f.virial.data() + 9);  // column-major
  if (!f.contacts.empty()) m["contacts"] = std::vector<double>(f.contacts.begin(), f.contacts.end());
  m["max_overlap_ratio"] = {f.max_overlap_ratio};
  if (!list_box.empty()) m["list_box"] = list_box;
  const ShearState& sh = pos.shear;
  if (sh.started)
    m["shear"] = {sh.tilt_start, sh.tilt_stop, sh.gradient_length, sh.h_rate,
                  static_cast<double>(sh.flip_due), sh.flip_xy, sh.flip_xz, sh.flip_yz};
  const PourState& po = pos.pour;
  if (po.started)
    m["pour"] = {static_cast<double>(po.inserted), static_cast<double>(po.batches),
                 static_cast<double>(po.last_batch_size), static_cast<double>(po.last_insert_step), po.layer_bottom};
  const NoseHooverState& nh = pos.nose_hoover;
  if (nh.started) {
    m["nh_omega"] = as_vector(nh.omega);
    m["nh_omega_dot"] = as_vector(nh.omega_dot);
    m["nh_omega_mass"] = as_vector(nh.omega_mass);
    m["nh_fixed_point"] = as_vector(nh.fixed_point);
    m["nh_scale_tilt"] = {nh.scale_tilt[0] ? 1.0 : 0.0, nh.scale_tilt[1] ? 1.0 : 0.0, nh.scale_tilt[2] ? 1.0 : 0.0};
    m["nh_mtk_term2"] = {nh.mtk_term2};
    if (!nh.etap.empty()) {
      m["nh_etap"] = nh.etap;
      m["nh_etap_dot"] = nh.etap_dot;
      m["nh_etap_dotdot"] = nh.etap_dotdot;
      m["nh_etap_mass"] = nh.etap_mass;
    }
  }
}

std::vector<double> unpack_checkpoint(const Snapshot& s, const std::string& file,
                                      ProtocolPosition& pos, ContactForces& f, io::RunIdentity& id) {
  const auto& m = s.run_state;
  if (s.run_case.empty() || !m.count("identity"))
    throw InputError(fmt::format("{}: holds no run identity (/jampack@run_case, /jampack/run_state/identity); "
                                 "it was not written by this jampack's run and cannot be continued",
                                 file));
  auto get = [&](const char* name, std::size_t size) -> const std::vector<double>& {
    const auto it = m.find(name);
    if (it == m.end())
      throw InputError(fmt::format("{}: /jampack/run_state/{} missing; expected a checkpoint written "
                                   "by jampack run", file, name));
    if (size && it->second.size() != size)
      throw InputError(fmt::format("{}: /jampack/run_state/{} has {} values; expected {}", file, name,
                                   it->second.size(), size));
    return it->second;
  };
  const auto& p = get("position", 4);
  pos.stage = static_cast<int>(p[0]);
  pos.stage_step = static_cast<std::int64_t>(p[1]);
  pos.stage_start_time = p[2];
  pos.stage_started = p[3] != 0;
  const auto& w = get("virial", 9);
  for (int k = 0; k < 9; ++k) f.virial.data()[k] = w[k];
  if (m.count("contacts")) {
    const auto& c = get("contacts", s.particles.size());
    f.contacts.assign(c.begin(), c.end());
  }
  f.max_overlap_ratio = get("max_overlap_ratio", 1)[0];
  const auto& ident = get("identity", 3);
  id.case_text = s.run_case;
  id.case_checksum = text_checksum(s.run_case);
  id.initial_checksum = s.run_initial;
  id.particles = static_cast<std::int64_t>(ident[0]);
  id.thermo_rows = static_cast<std::int64_t>(ident[1]);
  id.frames = static_cast<std::int64_t>(ident[2]);
  ShearState& sh = pos.shear;
  sh = ShearState{};
  if (m.count("shear")) {
    const auto& v = get("shear", 8);
    sh.started = true;
    sh.tilt_start = v[0];
    sh.tilt_stop = v[1];
    sh.gradient_length = v[2];
    sh.h_rate = v[3];
    sh.flip_due = static_cast<int>(v[4]);
    sh.flip_xy = v[5];
    sh.flip_xz = v[6];
    sh.flip_yz = v[7];
  }
  PourState& po = pos.pour;
  po = PourState{};
  if (m.count("pour")) {
    const auto& v = get("pour", 5);
    po.started = true;
    po.inserted = static_cast<std::int64_t>(v[0]);
    po.batches = static_cast<std::int64_t>(v[1]);
    po.last_batch_size = static_cast<std::int64_t>(v[2]);
    po.last_insert_step = static_cast<std::int64_t>(v[3]);
    po.layer_bottom = v[4];
  }
  NoseHooverState& nh = pos.nose_hoover;
  nh = NoseHooverState{};
  if (m.count("nh_omega_dot")) {
    nh.started = true;
    auto fill = [&](auto& a, const char* name) {
      const auto& v = get(name, a.size());
      for (std::size_t k = 0; k < a.size(); ++k) a[k] = v[k];
    };
    fill(nh.omega, "nh_omega");
    fill(nh.omega_dot, "nh_omega_dot");
    fill(nh.omega_mass, "nh_omega_mass");
    fill(nh.fixed_point, "nh_fixed_point");
    const auto& t = get("nh_scale_tilt", 3);
    nh.scale_tilt = {t[0] != 0, t[1] != 0, t[2] != 0};
    nh.mtk_term2 = get("nh_mtk_term2", 1)[0];
    if (m.count("nh_etap")) {
      nh.etap = get("nh_etap", 0);
      nh.etap_dot = get("nh_etap_dot", nh.etap.size() + 1);
      nh.etap_dotdot = get("nh_etap_dotdot", nh.etap.size());
      nh.etap_mass = get("nh_etap_mass", nh.etap.size());
    }
  }
  const auto it = m.find("list_box");
  return it == m.end() ? std::vector<double>{} : it->second;
}

}  // namespace jampack::sim
