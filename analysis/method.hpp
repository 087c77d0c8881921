// Which twin an analysis runs on: the fast kernel (gated against the reference on a sample before
// its result is used) or the reference itself (the definition; O(N^2) or O(N x vectors)).
#pragma once
#include <string>
#include <string_view>

#include "core/errors.hpp"

namespace jampack::analysis {

enum class Method { fast, reference };

inline std::string_view method_name(Method m) { return m == Method::fast ? "fast" : "reference"; }

// "fast" or "reference"; InputError naming `what` (the quantity, e.g. "structure factor method").
inline Method parse_method(std::string_view name, std::string_view what) {
  if (name == "fast") return Method::fast;
  if (name == "reference") return Method::reference;
  throw InputError(std::string(what) + " '" + std::string(name) + "': expected 'fast' or 'reference'");
}

}  // namespace jampack::analysis
