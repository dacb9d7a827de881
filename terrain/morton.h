// Morton (Z-order) codes of 2D grid cells, for visiting nearby points together: the ray
// caster sorts each batch of rays by them, the segment fitter orders placements by them.
// 16-bit cell coordinates in, a 32-bit interleaved code out (x in the even bits, z in the
// odd ones). Pure inline functions: thread-safe.
#pragma once

#include <cstdint>

namespace mocapforge::terrain {

// The low 16 bits of x spread to the even bits of the result.
inline std::uint32_t SpreadBits16(std::uint32_t x) {
  x &= 0xFFFFu;
  x = (x | (x << 8)) & 0x00FF00FFu;
  x = (x | (x << 4)) & 0x0F0F0F0Fu;
  x = (x | (x << 2)) & 0x33333333u;
  x = (x | (x << 1)) & 0x55555555u;
  return x;
}

// The Morton code of cell (x, z), each in [0, 65535].
inline std::uint32_t MortonCode(std::uint32_t x, std::uint32_t z) {
  return SpreadBits16(x) | (SpreadBits16(z) << 1);
}

}  // namespace mocapforge::terrain
