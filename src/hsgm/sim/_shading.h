// Per-hit shading shared by the renderer's two C++ paths (_raster.cpp: Open3D hits,
// _embree.cpp: hits traced here): the procedural texture factors and the colour of one
// pixel from the hit face's packed colour. The numpy reference of `texture_factor` is
// `hsgm.sim.renderer._texture_factor` (a test keeps them equal).
#pragma once

#include <cmath>
#include <cstdint>

namespace hsgm_shading {

enum Texture : uint8_t { PLAIN = 0, WOOD = 1, TILES = 2, FABRIC = 3, CARPET = 4, STONE = 5 };

inline float fract(float x) { return x - std::floor(x); }

// Integer hash of a lattice cell -> [0, 1). Mirrors `_hash_noise` in renderer.py.
inline float hash_noise(float a, float b, float c) {
  uint32_t h = static_cast<uint32_t>(static_cast<int32_t>(a)) * 73856093u ^
               static_cast<uint32_t>(static_cast<int32_t>(b)) * 19349663u ^
               static_cast<uint32_t>(static_cast<int32_t>(c)) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<float>(h & 0xFFFFu) / 65536.0f;
}

// A cheap periodic wave in [-1, 1] (a parabolic sine), period 2 pi. Mirrors `_wave`.
inline float wave(float x) {
  float u = fract(x * 0.15915494f) * 2.0f - 1.0f;  // [-1, 1)
  return 4.0f * u * (1.0f - std::fabs(u));
}

// Brightness factor of a procedural texture at world point (x, y, z).
inline float texture_factor(uint8_t tex, float x, float y, float z) {
  switch (tex) {
    case WOOD: {
      float plank = std::floor(y / 0.14f + 0.37f * std::floor(z / 0.14f));
      float seam = std::fabs(fract(y / 0.14f) - 0.5f);
      if (seam > 0.46f) return 0.75f;
      return 0.93f + 0.05f * wave(22.0f * x + 7.0f * plank) +
             0.06f * (hash_noise(plank, plank, plank) - 0.5f);
    }
    case TILES: {
      float a = std::fabs(fract(x / 0.4f) - 0.5f), b = std::fabs(fract(y / 0.4f) - 0.5f),
            c = std::fabs(fract(z / 0.4f) - 0.5f);
      // second largest of the three distances from the tile centre
      float hi = std::fmax(a, std::fmax(b, c)), lo = std::fmin(a, std::fmin(b, c));
      float mid = a + b + c - hi - lo;
      return mid > 0.46f ? 0.72f : 1.0f;
    }
    case FABRIC:
    case CARPET:
    case STONE: {
      float s = tex == STONE ? 6.0f : 25.0f;
      return 0.9f + 0.18f * hash_noise(std::floor(x * s), std::floor(y * s), std::floor(z * s));
    }
    default:
      return 1.0f;
  }
}

// rgb[0..2] = the packed RGBA colour's channels times `factor`, saturated at 255.
inline void write_rgb(uint32_t packed, float factor, uint8_t* rgb) {
  for (int k = 0; k < 3; ++k) {
    float v = static_cast<float>((packed >> (8 * k)) & 0xFFu) * factor;
    rgb[k] = static_cast<uint8_t>(v > 255.0f ? 255.0f : v);
  }
}

}  // namespace hsgm_shading
