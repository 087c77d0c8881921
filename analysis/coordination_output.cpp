#include "analysis/coordination_output.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "core/io/h5md_frames.hpp"
#include "core/io/xyz.hpp"

namespace jampack::analysis {

bool CoordinationOutput::format_of(const std::string& path, Format& format) {
  const auto ends_with = [&](const char* e) {
    const std::string x(e);
    return path.size() > x.size() && path.compare(path.size() - x.size(), x.size(), x) == 0;
  };
  if (ends_with(".csv")) format = Format::csv;
  else if (ends_with(".xyz") || ends_with(".extxyz")) format = Format::xyz;
  else if (ends_with(".h5") || ends_with(".h5md")) format = Format::h5md;
  else return false;
  return true;
}

CoordinationOutput::CoordinationOutput(const std::string& path, Format format, const std::string& name)
    : path_(path), format_(format) {
  io::check_output_location(path, name);
  if (format == Format::csv) {
    rows_file_ = std::make_unique<io::TemporaryOutput>(path + ".rows");
    text_ = std::make_unique<io::TextFileWriter>(rows_file_->temporary(), path, false);
    return;
  }
  file_ = std::make_unique<io::TemporaryOutput>(path);
  if (format == Format::h5md)
    std::filesystem::remove(file_->temporary());  // a stale one would be appended to
  else
    text_ = std::make_unique<io::TextFileWriter>(file_->temporary(), path, false);
}

void CoordinationOutput::add_frame(const Snapshot& s, const CoordinationResult& res, const std::vector<double>& W,
                                   const std::string& prefix, const Provenance& provenance,
                                   const std::string& convention) {
  if (format_ == Format::csv) {
    const Particles& p = s.particles;
    for (std::size_t r = 0; r < res.rows.size(); ++r) {
      const std::size_t i = res.rows[r];
      text_->print("{}{},{:.17g},{:.17g},{:.17g},{:.17g}", prefix, p.id[i], p.position[3 * i], p.position[3 * i + 1],
                   p.position[3 * i + 2], p.has_radius() ? p.radius[i] : 0.5 * res.sigma);
      for (std::size_t k = 0; k < W.size(); ++k) text_->print(",{},{:.17g}", res.n(k, r), res.c[k][r]);
      text_->write("\n");
    }
    return;
  }
  const Snapshot rows = coordination_snapshot(s, res, W);
  if (format_ == Format::xyz) {
    io::write_xyz(*text_, rows, provenance, rows.properties);
  } else {
    Provenance with_convention = provenance;
    with_convention.extra.push_back(convention);
    io::append_h5md_frame(file_->temporary(), rows, with_convention, {});
  }
}

void CoordinationOutput::finish(const std::string& header) {
  if (format_ == Format::xyz) {
    text_->close();
    file_->commit();
  } else if (format_ == Format::h5md) {
    file_->commit();
  } else {
    text_->close();
    io::TemporaryOutput out(path_);
    io::TextFileWriter w(out.temporary(), path_, false);
    w.write(header);
    w.append_file(rows_file_->temporary());
    w.close();
    out.commit();
  }
}

}  // namespace jampack::analysis
