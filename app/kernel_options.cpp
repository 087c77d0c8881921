#include "app/kernel_options.hpp"

#include "app/cli_checks.hpp"

namespace jampack::app {

void add_kernel_options(CLI::App* c, KernelOptions& o, const std::string& max_overlap_help) {
  c->add_option("--kernel", o.kernel, "fast (cell + Verlet list) or reference (all pairs)")
      ->default_val("fast")
      ->check(CLI::IsMember({"fast", "reference"}));
  c->add_option("--threads", o.threads, "OpenMP threads (default: all)")->check(integer_in(1, max_threads));
  c->add_option("--skin", o.skin, "neighbour-list skin (length; default 0.1 diameter)")->check(positive_number);
  c->add_option("--max-overlap", o.max_overlap, max_overlap_help)->default_val(0.5)->check(positive_number);
  c->add_flag("--no-check", o.no_check, "skip the fast-vs-reference check on a sample");
  add_check_tolerance_options(c, o.check_tolerances);
}

void add_check_tolerance_options(CLI::App* c, compare::ContactTolerances& t) {
  c->add_option("--check-force-tolerance", t.force,
                "the check's largest force, torque and virial difference, relative to the largest value")
      ->capture_default_str()
      ->check(non_negative_number);
  c->add_option("--check-trajectory-tolerance", t.trajectory,
                "the check's largest position (diameters), velocity, spin, spring (and moving-box)\n"
                "difference after its steps, relative")
      ->capture_default_str()
      ->check(non_negative_number);
}

}  // namespace jampack::app
