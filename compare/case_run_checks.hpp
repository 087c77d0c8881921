// The checks `jampack run` (and jampack.run) hands to sim::run_case (sim/case_run.hpp): the
// contact-kernel gate on 300 spheres of the case's scene for 1000 steps, under nph tri and, if the
// case shears, as its first shear stage does (check_contact_kernel), and the all-pairs contact
// audit (count_touching_pairs).
#pragma once
#include "compare/contacts_compare.hpp"
#include "sim/case_run.hpp"

namespace jampack::compare {

sim::CaseRunChecks case_run_checks(const ContactTolerances& tolerances = {});

}  // namespace jampack::compare
