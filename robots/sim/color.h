#pragma once

#include <algorithm>
#include <cstdint>

namespace gnm::sim {

// Voxel colours are packed 0xAARRGGBB; a voxel is occupied exactly when its alpha is non-zero,
// so one 32-bit load answers both "is it there?" and "what colour is it?".
constexpr std::uint32_t kEmpty = 0;

constexpr std::uint32_t rgb(int r, int g, int b) {
  auto c = [](int v) { return static_cast<std::uint32_t>(v < 0 ? 0 : v > 255 ? 255 : v); };
  return 0xFF000000u | (c(r) << 16) | (c(g) << 8) | c(b);
}
constexpr int red(std::uint32_t c) { return static_cast<int>((c >> 16) & 0xFF); }
constexpr int green(std::uint32_t c) { return static_cast<int>((c >> 8) & 0xFF); }
constexpr int blue(std::uint32_t c) { return static_cast<int>(c & 0xFF); }
constexpr bool occupied(std::uint32_t c) { return (c >> 24) != 0; }

// Scales brightness (factor 1 keeps the colour).
inline std::uint32_t shade(std::uint32_t c, double f) {
  return rgb(static_cast<int>(red(c) * f + 0.5), static_cast<int>(green(c) * f + 0.5),
             static_cast<int>(blue(c) * f + 0.5));
}
// Linear blend: t = 0 gives a, t = 1 gives b.
inline std::uint32_t mix(std::uint32_t a, std::uint32_t b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  auto m = [t](int x, int y) { return static_cast<int>(x + (y - x) * t + 0.5); };
  return rgb(m(red(a), red(b)), m(green(a), green(b)), m(blue(a), blue(b)));
}

}  // namespace gnm::sim
