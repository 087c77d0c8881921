// One table of a TOML case file, read key by key: typed getters that name the file, the table and
// the key in every error with the allowed range, and a final check that no unknown key was given
// (a typo must not silently fall back to a default). Used by read_scene (core/contact_params.cpp)
// and read_protocol (core/protocol.cpp), so every table of a case file reports alike.
#pragma once
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"

namespace jampack {

class CaseTable {
 public:
  // `name` is how errors show the table: "interaction" gives "[interaction] key ...",
  // "stage 2 (compress)" gives "[stage 2 (compress)] key ...".
  CaseTable(const toml::table* t, std::string file, std::string name)
      : t_(t), file_(std::move(file)), name_(std::move(name)) {}

  bool has(const std::string& key) const { return t_ && t_->contains(key); }

  // A number in [lo, hi]; an integer in the file is read as a number too.
  double number(const std::string& key, double fallback, bool required, double lo, double hi,
                const char* expected) {
    seen_.push_back(key);
    const toml::node* n = t_ ? t_->get(key) : nullptr;
    if (!n) {
      if (required) fail(key, fmt::format("missing; expected {}", expected));
      return fallback;
    }
    const auto v = n->value<double>();
    if (!v) fail(key, fmt::format("is not a number; expected {}", expected));
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      fail(key, fmt::format("= {} is out of range; expected {}", *v, expected));
    return *v;
  }

  // An integer in [lo, hi]; a float such as 1e5 is accepted when it is an exact integer.
  std::int64_t integer(const std::string& key, std::int64_t fallback, bool required,
                       std::int64_t lo, std::int64_t hi, const char* expected) {
    seen_.push_back(key);
    const toml::node* n = t_ ? t_->get(key) : nullptr;
    if (!n) {
      if (required) fail(key, fmt::format("missing; expected {}", expected));
      return fallback;
    }
    std::int64_t v = 0;
    if (const auto i = n->value_exact<std::int64_t>()) {
      v = *i;
    } else if (const auto d = n->value_exact<double>();
               d && std::isfinite(*d) && std::floor(*d) == *d && std::fabs(*d) < 9.2e18) {
      v = static_cast<std::int64_t>(*d);
    } else {
      fail(key, fmt::format("is not an integer; expected {}", expected));
    }
    if (v < lo) fail(key, fmt::format("= {} is out of range; expected {}", v, expected));
    if (v > hi) fail(key, fmt::format("= {} is out of range; expected {}, at most {}", v, expected, hi));
    return v;
  }

  bool boolean(const std::string& key, bool fallback) {
    seen_.push_back(key);
    const toml::node* n = t_ ? t_->get(key) : nullptr;
    if (!n) return fallback;
    const auto v = n->value<bool>();
    if (!v) fail(key, "is not true/false");
    return *v;
  }

  std::string string(const std::string& key, const std::string& fallback, bool required,
                     const char* expected) {
    seen_.push_back(key);
    const toml::node* n = t_ ? t_->get(key) : nullptr;
    if (!n) {
      if (required) fail(key, fmt::format("missing; expected {}", expected));
      return fallback;
    }
    const auto v = n->value_exact<std::string>();
    if (!v) fail(key, fmt::format("is not a string; expected {}", expected));
    return *v;
  }

  template <class E>
  E choice(const std::string& key, E fallback, const std::map<std::string, E>& names) {
    seen_.push_back(key);
    const toml::node* n = t_ ? t_->get(key) : nullptr;
    if (!n) return fallback;
    const auto v = n->value<std::string>();
    std::string allowed;
    for (const auto& [name, e] : names) allowed += (allowed.empty() ? "\"" : ", \"") + name + "\"";
    if (!v || !names.count(*v))
      fail(key, fmt::format("= {}; expected one of {}", n->is_string() ? "\"" + *v + "\"" : "a non-string", allowed));
    return names.at(*v);
  }

  void mark_read(const std::string& key) { seen_.push_back(key); }
  void no_unknown_keys() const { no_unknown_keys_in(t_); }
  // Every key of `t` was read (or is in `also`): for a table whose keys were merged into this one.
  void no_unknown_keys_in(const toml::table* t, const std::vector<std::string>& also = {}) const {
    if (!t) return;
    for (const auto& [k, v] : *t) {
      const std::string key(k.str());
      if (std::find(seen_.begin(), seen_.end(), key) == seen_.end() &&
          std::find(also.begin(), also.end(), key) == also.end())
        fail(key, "is not a known key of this table");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(fmt::format("{}: [{}] {} {}", file_, name_, key, what));
  }

 private:
  const toml::table* t_;
  std::string file_, name_;
  std::vector<std::string> seen_;
};

}  // namespace jampack
