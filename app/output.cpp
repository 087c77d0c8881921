#include "app/output.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>

#include "core/errors.hpp"

namespace jampack::app {

void write_text_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(fmt::format("{}: cannot open for writing", tmp));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw InputError(fmt::format("{}: write failed (disk full?)", tmp));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw InputError(fmt::format("{}: cannot rename {} into place", path, tmp));
}

void write_binned_sq(const std::string& path, const std::vector<SqBin>& bins,
                     const Provenance& provenance) {
  std::string out = provenance.as_comment_lines();
  out += "q_mean,S_mean,S_sem,n_vectors\n";
  for (const auto& b : bins)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", b.q_mean, b.S_mean, b.S_sem, b.n_vectors);
  write_text_file_atomically(path, out);
}

void write_per_vector_sq(const std::string& path, const QVectorSet& set,
                         const std::vector<double>& S, const Provenance& provenance) {
  std::string out = provenance.as_comment_lines();
  out += "h,k,l,qx,qy,qz,q,S\n";
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int sign : {1, -1}) {
      const auto& m = set.hkl[i];
      const auto& q = set.q[i];
      out += fmt::format("{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", sign * m[0],
                         sign * m[1], sign * m[2], sign * q(0) + 0.0, sign * q(1) + 0.0,
                         sign * q(2) + 0.0, set.q_norm[i], S[i]);
    }
  write_text_file_atomically(path, out);
}

void plot_sq(const std::string& csv, const std::string& png) {
  const std::string script = std::string(JAMPACK_TOOLS_DIR) + "/plot_sq.py";
  if (!std::filesystem::exists(script))
    throw InputError(fmt::format("--plot: the plotting script {} is missing", script));
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' -o '{}'", script, csv, png);
  if (std::system(cmd.c_str()) != 0)
    throw InputError(fmt::format("--plot {}: plotting failed (needs Debian's python3-matplotlib; "
                                 "command: {})",
                                 png, cmd));
}

}  // namespace jampack::app
