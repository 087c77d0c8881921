// The standard small inputs on which the S(q) twins must agree: random points, large legal tilts,
// a commensurate crystal, a replicated configuration, a re-tilted crystal, a 2D slab of a bed and
// a folded high-q set. Run by `jampack compare sq` and by tests/test_compare_sq.cpp.
#pragma once
#include <string>
#include <vector>

#include "core/qvectors.hpp"

namespace jampack::compare {

struct SqCase {
  std::string name;
  FractionalPoints points;
  QVectorSet set;
};

std::vector<SqCase> standard_sq_cases();

}  // namespace jampack::compare
