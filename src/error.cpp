#include "ricci/error.hpp"

#include <fmt/format.h>

namespace ricci {

std::string format_indices(std::span<const int> indices, std::size_t max_shown) {
  std::string out;
  const std::size_t shown = std::min(indices.size(), max_shown);
  for (std::size_t i = 0; i < shown; ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(indices[i]);
  }
  if (indices.size() > shown) out += fmt::format(" (and {} more)", indices.size() - shown);
  return out;
}

}  // namespace ricci
