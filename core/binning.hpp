// Spherical (or circular) average of S over the vectors of a QVectorSet, in bins of |q|.
//
// Bin b holds the vectors with (b - 1/2) dq <= |q| < (b + 1/2) dq: bins are centred on multiples of
// dq, so with the default dq = 2 pi / L the lattice shells of a cubic box sit mid-bin, not on edges. Each bin reports q_mean (the mean |q| of its
// member vectors, not the bin centre), S_mean, S_sem and n_vectors. Counts refer to the full
// lattice (each stored half-space vector stands for q and -q, so n_vectors is twice the number
// stored); S_sem = std(S)/sqrt(n_independent) over the independent (half-space) vectors, since S(q)
// and S(-q) are one measurement. Empty bins are omitted. q = 0 never enters.
#pragma once
#include <vector>

#include "core/qvectors.hpp"

namespace jampack {

struct SqBin {
  double q_mean = 0;
  double S_mean = 0;
  double S_sem = 0;  // 0 when the bin holds one independent vector
  long n_vectors = 0;
};

std::vector<SqBin> bin_by_q(const QVectorSet& set, const std::vector<double>& S, double dq);

// Default bin width: one reciprocal spacing, 2 pi / L_max (L_max the longest edge in use).
double default_bin_width(const Box& box, int dims);

// Default q_max of `jampack sq` and `jampack compare sq`: 1.6 x 2 pi rho^(1/d), capped at Miller
// index 127 (see binning.cpp).
double default_q_max(const Box& box, std::size_t n, int dims);

}  // namespace jampack
