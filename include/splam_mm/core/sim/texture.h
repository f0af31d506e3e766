// Textures of the simulator: RGB images with a physical size, tiled over walls, floor and ceiling.
// Procedural kinds are generated from a seed (deterministic); photos are read from image files
// (e.g. Debian's wallpaper packages) and replaced by their procedural fallback when unreadable.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/sim/world.h"

namespace splam_mm {
namespace core {
namespace sim {

struct Texture {
  std::string name;
  int width = 0, height = 0;    // px
  std::vector<uint8_t> rgb;     // row-major, 3 bytes per texel, row 0 = top of the tile
  double width_m = 1.0, height_m = 1.0;  // physical size of one tile (m)

  /** Bilinear sample at (u, v) metres: u to the right along the surface, v up from the tile's
   *  bottom edge; the texture repeats in both directions. out: RGB 0..255. */
  void sample(double u, double v, float out[3]) const {
    const float fx = static_cast<float>(u * (width / width_m) - 0.5);
    const float fy = static_cast<float>((height - 1) - v * (height / height_m) + 0.5);
    const float x0f = std::floor(fx), y0f = std::floor(fy);
    const float ax = fx - x0f, ay = fy - y0f;
    const int x0 = wrap(static_cast<int>(x0f), width), x1 = x0 + 1 == width ? 0 : x0 + 1;
    const int y0 = wrap(static_cast<int>(y0f), height), y1 = y0 + 1 == height ? 0 : y0 + 1;
    const uint8_t* p00 = &rgb[3 * (y0 * width + x0)];
    const uint8_t* p01 = &rgb[3 * (y0 * width + x1)];
    const uint8_t* p10 = &rgb[3 * (y1 * width + x0)];
    const uint8_t* p11 = &rgb[3 * (y1 * width + x1)];
    for (int c = 0; c < 3; ++c) {
      const float top = p00[c] + ax * (p01[c] - p00[c]);
      const float bot = p10[c] + ax * (p11[c] - p10[c]);
      out[c] = top + ay * (bot - top);
    }
  }

 private:
  static int wrap(int i, int n) {
    if (static_cast<unsigned>(i) < static_cast<unsigned>(n)) return i;  // in the first tile
    i %= n;
    return i < 0 ? i + n : i;
  }
};

class TextureLibrary {
 public:
  /** Generates every texture of the world. Unreadable photos fall back to their `fallback`
   *  (a warning is appended) or fail when they have none. */
  Status build(const World& world, std::vector<std::string>* warnings);
  /** Index of a named texture, -1 if unknown. */
  int id(const std::string& name) const;
  const Texture& get(int id) const { return textures_[id]; }
  int size() const { return static_cast<int>(textures_.size()); }
  /** Adds a texture (e.g. a person's clothes) and returns its id. */
  int add(Texture texture);

 private:
  std::vector<Texture> textures_;
  std::map<std::string, int> ids_;
};

/** Generates the texture of a procedural spec (kPhoto is not procedural: use TextureLibrary). */
Texture makeProceduralTexture(const TextureSpec& spec);
/** Reads a photo texture; false with *error set when the file is missing or unreadable. */
bool loadPhotoTexture(const TextureSpec& spec, Texture* texture, std::string* error);
/** Clothes of a person wrapped around a cylinder: u = arc length (m), v = height (m). */
Texture makePersonTexture(const Person& person);

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
