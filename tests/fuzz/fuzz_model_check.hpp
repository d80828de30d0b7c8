// What fuzz_model_bpt and fuzz_model_obj require of a parse: a refusal names
// its reason; an accepted model holds only patches that pass validate_patch
// and evaluate without sanitizer findings.
#pragma once

#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace dp::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

inline void check_parsed(const Result<Model>& model) {
  if (!model) {
    if (model.error().message.empty()) std::abort();
    return;
  }
  for (const Patch& patch : model.value().patches) {
    if (!validate_patch(patch)) std::abort();
    for (double t : {0.0, 0.5, 1.0})
      evaluate(patch, patch.u0 + t * (patch.u1 - patch.u0), patch.v0 + t * (patch.v1 - patch.v0));
  }
}

} // namespace dp::fuzz
