// The pour stage of `jampack run`: deposition under gravity onto a flat floor (the paper's End
// Matter beds), from [initial] kind = "empty" (a box periodic in x and y, open above the floor).
//
// Insertion. A batch of min(batch, n - inserted) spheres is placed at rest (v = omega = 0), without
// overlap, in the layer
//   z_bottom = bed_top + drop_height <= z <= z_bottom + layer,
// bed_top = the highest sphere top max(z_i + R_i) over every sphere already in the box (the floor's
// z when there is none), so a new batch overlaps nothing falling or at rest. Diameters follow
// [particles] (uniform in d (1 +- p)); centres by random sequential addition, uniform in the layer
// (x, y periodic, z in [z_bottom + R, z_top - R]), each tried up to 1000 times before the batch is
// declared not placeable. The generator is std::mt19937_64 seeded from ([run] seed, batch index),
// so a batch does not depend on the run's history and a restart needs no generator state; ids run
// 1, 2, ... in insertion order.
// When. The first batch at the stage's step 0; the next one insert_every steps after the last, or
// with insert_every = 0 at the end of the first step at which every sphere of the last batch has
// fallen clear of the layer it was placed in (z_i + R_i < that layer's z_bottom).
// The box. x and y as [initial] box_xy; z from the floor to the top of the highest layer so far
// (it grows with each batch; the contact kernels bin z by the particles' own range).
// The end. After the last batch, the stage stops once KE_trans / N < settle_ke (tested every
// check_every steps) or at max_steps.
// thermo.csv: n_inserted, and bed_height = the highest sphere top among the spheres that touch the
// floor or another sphere, minus the floor's z (the falling batch is not part of the bed).
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "core/protocol.hpp"
#include "sim/run.hpp"

namespace jampack::sim {

// What the pour stage carries from step to step (a checkpoint holds it).
struct PourState {
  bool started = false;
  std::int64_t inserted = 0;            // spheres placed so far
  std::int64_t batches = 0;             // batches placed so far
  std::int64_t last_batch_size = 0;     // ids inserted - last_batch_size + 1 .. inserted
  std::int64_t last_insert_step = 0;    // the stage step of the last insertion
  double layer_bottom = 0;              // z_bottom of the last batch's layer
};

// The state a pour starts from: the empty box of [initial] kind = "empty" (x, y periodic from 0,
// z from the floor up by one largest diameter).
Snapshot empty_pour_box(const Protocol& protocol);

// The bed's height (see above) of the current state: particles touching the floor or another one.
double bed_height(const RunState& s, double floor_z);

// Whether sphere i touches the floor at floor_z (its bottom at or below it): part of the bed whatever
// its pair contacts (bed_height), and, without any, a sphere alone on the floor (the settle rule).
inline bool touches_floor(const Particles& p, std::size_t i, double floor_z) {
  return p.position[3 * i + 2] - p.radius[i] <= floor_z;
}

// The hooks of a pour stage: plain velocity Verlet (with the scene's floor and gravity) and an
// insertion check at the end of each step. The first batch is placed here (the stage's step 0)
// unless the state is a continued one. `done` is the stage's step counter (the steps before this).
std::unique_ptr<StepHooks> make_pour_hooks(const StageSpec& stage, const Scene& scene, std::uint64_t seed,
                                           PourState& pour, const std::int64_t& done, RunState& state);

}  // namespace jampack::sim
