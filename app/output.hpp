// Result files of the command line: CSV tables (written to FILE.tmp, then renamed) and plots.
#pragma once
#include <string>
#include <vector>

#include "core/binning.hpp"
#include "core/provenance.hpp"
#include "core/qvectors.hpp"

namespace jampack::app {

// Header q_mean,S_mean,S_sem,n_vectors after # provenance lines; doubles with 17 digits.
void write_binned_sq(const std::string& path, const std::vector<SqBin>& bins,
                     const Provenance& provenance);
// Header h,k,l,qx,qy,qz,q,S; each stored vector and its negative.
void write_per_vector_sq(const std::string& path, const QVectorSet& set,
                         const std::vector<double>& S, const Provenance& provenance);
// Runs tools/plot_sq.py (Debian's /usr/bin/python3 with matplotlib) on a binned CSV.
void plot_sq(const std::string& csv, const std::string& png);

// Writes `text` to path via path.tmp + rename; InputError naming the path if it cannot.
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace jampack::app
