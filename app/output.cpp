#include "app/output.hpp"

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>

#include "analysis/structure_factor.hpp"
#include "core/errors.hpp"
#include "core/io/output_files.hpp"

namespace jampack::app {

std::string binned_sq_csv(const std::vector<SqBin>& bins, const Provenance& provenance) {
  std::string out = provenance.as_comment_lines();
  out += "q_mean,S_mean,S_sem,n_vectors\n";
  for (const auto& b : bins)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{}\n", b.q_mean, b.S_mean, b.S_sem, b.n_vectors);
  return out;
}

std::string per_vector_sq_csv(const QVectorSet& set, const std::vector<double>& S,
                              const Provenance& provenance) {
  std::string out = provenance.as_comment_lines();
  out += "h,k,l,qx,qy,qz,q,S\n";
  const analysis::PerVectorRows r = analysis::per_vector_rows(set, S);
  for (std::size_t i = 0; i < r.size(); ++i)
    out += fmt::format("{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", r.h[i], r.k[i], r.l[i], r.qx[i], r.qy[i],
                       r.qz[i], r.q[i], r.S[i]);
  return out;
}

void plot_sq(const std::string& csv, const std::string& png_path, const std::string& final_png,
             const std::string& label) {
  const std::string script = std::string(JAMPACK_TOOLS_DIR) + "/plot_sq.py";
  if (!std::filesystem::exists(script))
    throw OutputError(fmt::format("--plot: the plotting script {} is missing", script));
  std::string format = std::filesystem::path(final_png).extension().string();
  if (!format.empty()) format.erase(0, 1);
  if (format.empty()) format = "png";
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' -o '{}' --format '{}' --label '{}'",
                                      script, csv, png_path, format, label);
  if (std::system(cmd.c_str()) != 0)
    throw OutputError(fmt::format("--plot {}: plotting failed (needs Debian's python3-matplotlib "
                                  "and an image format it knows; command: {})",
                                  final_png, cmd));
}

}  // namespace jampack::app
