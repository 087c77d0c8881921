// Spatial re-ordering of the particle arrays for cache locality: particles in the same cell of
// the fractional grid (cells about `cell_size` wide, third axis slowest) become neighbours in
// memory, so the contact kernel's pair loop reads nearby entries. The order is canonical: by
// cell, and by id within a cell, so it depends only on the positions and ids, never on the order
// the particles come in (a file's row order) nor on the thread count. Contact history is keyed
// by particle id (fast/contacts.hpp), so it follows the particles.
#pragma once
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/particles.hpp"

namespace jampack::sim {

// The permutation: new index k holds old particle order[k]. `position` (3 per particle) gives
// the cells; it may be other positions than p.position (those of a neighbour list's build).
std::vector<std::size_t> cell_order(const Box& box, const std::vector<double>& position,
                                    const std::vector<std::int64_t>& id, double cell_size);
inline std::vector<std::size_t> cell_order(const Box& box, const Particles& p, double cell_size) {
  return cell_order(box, p.position, p.id, cell_size);
}

// The cell size a run sorts by: the contact list's cutoff, the largest diameter plus the skin.
double sort_cell_size(const Particles& p, double skin);

// The permutation that sorts the particles by id (the order of the files a run writes).
std::vector<std::size_t> id_order(const Particles& p);

// Applies `order` to one array of `per` values a particle (new row k = old row order[k]); an
// empty array (a quantity not present) is left empty, one of any other length is a logic error.
template <class T>
void permute_rows(std::vector<T>& v, const std::vector<std::size_t>& order, std::size_t per) {
  if (v.empty()) return;
  if (v.size() != per * order.size())
    throw std::logic_error("permute_rows: an array of another particle count");
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t c = 0; c < per; ++c) out[per * k + c] = v[per * order[k] + c];
  v.swap(out);
}

// Applies `order` to every per-particle array of p (those present) and to `mass`.
void permute(Particles& p, std::vector<double>& mass, const std::vector<std::size_t>& order);

// The same for a whole state: its particles, `mass`, and the neighbour list's reference positions
// (s.list_reference_position, one per particle, when present), which must stay in the particles'
// order for a continued run to rebuild that list.
void permute(Snapshot& s, std::vector<double>& mass, const std::vector<std::size_t>& order);

}  // namespace jampack::sim
