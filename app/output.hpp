// Result files of the command line: CSV tables and plots, each written to FILE.tmp and renamed
// into place (core/io/output_files.hpp), so a failed command leaves every existing output as it was.
#pragma once
#include <string>
#include <vector>

#include "core/binning.hpp"
#include "core/io/output_files.hpp"
#include "core/provenance.hpp"
#include "core/qvectors.hpp"

namespace jampack::app {

// Header q_mean,S_mean,S_sem,n_vectors after # provenance lines; doubles with 17 digits.
std::string binned_sq_csv(const std::vector<SqBin>& bins, const Provenance& provenance);
// Header h,k,l,qx,qy,qz,q,S; each stored vector and its negative.
std::string per_vector_sq_csv(const QVectorSet& set, const std::vector<double>& S,
                              const Provenance& provenance);

// Runs tools/plot_sq.py (Debian's /usr/bin/python3 with matplotlib) on a binned CSV, writing the
// image to `png_path` in the format of `final_png`'s extension (png_path may be a temporary), with
// `label` as the legend entry.
void plot_sq(const std::string& csv, const std::string& png_path, const std::string& final_png,
             const std::string& label);

// The text writers of core/io/output_files.hpp, used by every command.
using io::write_text_file;
using io::write_text_file_atomically;

}  // namespace jampack::app
