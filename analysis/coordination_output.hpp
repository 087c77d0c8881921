// The output file of `jampack coord`, frame by frame, each format made complete in a temporary and
// renamed into place by finish() (an existing file is kept until then; a failure leaves none):
//   csv   one row per particle of the field: [frame,step,]id,x,y,z,radius,n_W<W>,c_W<W>,...; the
//         rows are streamed to a temporary of their own while the # header (per-frame summaries,
//         known only after the last frame) waits, then both are copied into the output's
//         temporary: memory holds no table (1.2 GB of text at N = 1e7);
//   xyz   extended XYZ, one frame per input frame, the field's particles with properties
//         n_W<W>:I:1 and c_W<W>:R:1 (OVITO);
//   h5md  the field's particles with elements /particles/all/n_W<W>, c_W<W>, frames appended.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "analysis/coordination.hpp"
#include "core/io/output_files.hpp"
#include "core/io/text_writer.hpp"
#include "core/provenance.hpp"

namespace jampack::analysis {

class CoordinationOutput {
 public:
  enum class Format { csv, xyz, h5md };
  // By the path's extension (.csv; .xyz, .extxyz; .h5, .h5md); false if none of them.
  static bool format_of(const std::string& path, Format& format);
  // `name` is how messages name the output (the CLI's "-o").
  CoordinationOutput(const std::string& path, Format format, const std::string& name);
  // One frame: the rows of `result` on `snapshot`, W as computed. `prefix` starts each CSV row
  // ("frame,step," for --frame all); `convention` is the H5MD frame's line on n_W and c_W.
  void add_frame(const Snapshot& snapshot, const CoordinationResult& result, const std::vector<double>& W,
                 const std::string& prefix, const Provenance& provenance, const std::string& convention);
  // Writes `header` (CSV: # lines and the column line) before the rows, and renames into place.
  void finish(const std::string& header);

 private:
  std::string path_;
  Format format_;
  std::unique_ptr<io::TemporaryOutput> file_;       // xyz, h5md: the output's temporary
  std::unique_ptr<io::TemporaryOutput> rows_file_;  // csv: the rows' temporary (the output's is made by finish)
  std::unique_ptr<io::TextFileWriter> text_;        // xyz: the output; csv: the rows
};

}  // namespace jampack::analysis
