#include "table_texture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace edgegrasp::sim {

namespace {

double lattice(std::int64_t ix, std::int64_t iy, std::uint64_t salt) {
  std::uint64_t h = salt ^ (static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ULL) ^
                    (static_cast<std::uint64_t>(iy) * 0xC2B2AE3D27D4EB4FULL);
  h = (h ^ (h >> 31U)) * 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29U;
  return static_cast<double>(h >> 11U) * 0x1.0p-53;
}

double smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}

struct Colour {
  double r, g, b;
};

Colour mix(Colour a, Colour b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

Colour random_table_colour(Rng& rng) {
  // Muted tones (wood, grey, beige, pale blue/green) keep objects distinguishable.
  const double base = rng.uniform(0.35, 0.85);
  return {base * rng.uniform(0.8, 1.15), base * rng.uniform(0.8, 1.05),
          base * rng.uniform(0.7, 1.0)};
}

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0), 0L, 255L));
}

}  // namespace

double value_noise(double x, double y, double cell, std::uint64_t salt) {
  const double fx = x / cell;
  const double fy = y / cell;
  const double x0 = std::floor(fx);
  const double y0 = std::floor(fy);
  const auto ix = static_cast<std::int64_t>(x0);
  const auto iy = static_cast<std::int64_t>(y0);
  const double tx = smooth(fx - x0);
  const double ty = smooth(fy - y0);
  const double top =
      lattice(ix, iy, salt) + (lattice(ix + 1, iy, salt) - lattice(ix, iy, salt)) * tx;
  const double bottom =
      lattice(ix, iy + 1, salt) + (lattice(ix + 1, iy + 1, salt) - lattice(ix, iy + 1, salt)) * tx;
  return top + (bottom - top) * ty;
}

double fractal_noise(double x, double y, double cell, std::uint64_t salt) {
  double sum = 0.0;
  double amplitude = 0.5;
  for (int octave = 0; octave < 4; ++octave) {
    sum += amplitude * value_noise(x, y, cell, salt + static_cast<std::uint64_t>(octave));
    cell *= 0.5;
    amplitude *= 0.5;
  }
  return sum / 0.9375;  // 0.5 + 0.25 + 0.125 + 0.0625
}

void draw_table(const SceneConfig& config, Rng& rng, RgbImage& image) {
  const int w = config.width;
  const int h = config.height;
  const std::uint64_t salt = rng.next_u64();
  const Colour c0 = random_table_colour(rng);
  const Colour c1 = random_table_colour(rng);
  const int style = config.table_textures.empty() ? rng.uniform_int(0, 4) : -1;
  const double grain_angle = rng.uniform(0.0, std::numbers::pi);
  const double freq = rng.uniform(0.05, 0.25);
  const double tile = rng.uniform(24.0, 64.0);
  // Light: a linear gradient from a random direction plus a vignette.
  const double light_angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double light_strength = rng.uniform(0.0, 0.25);
  const RgbImage* photo = nullptr;
  int off_x = 0, off_y = 0;
  if (style < 0) {
    const auto pick = static_cast<std::size_t>(
        rng.uniform_int(0, static_cast<int>(config.table_textures.size()) - 1));
    photo = &config.table_textures[pick];
    off_x = rng.uniform_int(0, std::max(0, photo->width - 1));
    off_y = rng.uniform_int(0, std::max(0, photo->height - 1));
  }
  const double cx = 0.5 * w;
  const double cy = 0.5 * h;
  const double diag = std::hypot(cx, cy);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double px = x;
      const double py = y;
      Colour c{};
      switch (style) {
        case 0: {  // wood: rings along the grain, bent by noise
          const double along = px * std::cos(grain_angle) + py * std::sin(grain_angle);
          const double ring =
              0.5 + 0.5 * std::sin(along * freq + 6.0 * fractal_noise(px, py, 64.0, salt));
          c = mix(c0, mix(c0, c1, 0.5), ring);
          break;
        }
        case 1: {  // woven cloth
          const double weave = 0.5 + 0.25 * std::sin(px * 1.3) + 0.25 * std::sin(py * 1.3);
          c = mix(c0, c1, 0.3 * weave + 0.4 * fractal_noise(px, py, 32.0, salt));
          break;
        }
        case 2: {  // granite speckle
          const double n = fractal_noise(px, py, 8.0, salt);
          c = mix(c0, c1, n);
          if (value_noise(px, py, 1.5, salt + 99) > 0.93) c = mix(c, {0.1, 0.1, 0.1}, 0.6);
          break;
        }
        case 3: {  // tiles with grout
          const double gx = std::fmod(px, tile);
          const double gy = std::fmod(py, tile);
          const bool grout = gx < 2.0 || gy < 2.0;
          const auto checker = (static_cast<int>(px / tile) + static_cast<int>(py / tile)) % 2;
          c = grout ? mix(c0, {0.2, 0.2, 0.2}, 0.5) : (checker == 0 ? c0 : mix(c0, c1, 0.3));
          c = mix(c, c1, 0.15 * fractal_noise(px, py, 16.0, salt));
          break;
        }
        case 4: {  // paper/plastic: nearly plain with blotches
          c = mix(c0, c1, 0.2 * fractal_noise(px, py, 96.0, salt));
          break;
        }
        default: {  // tiled natural image
          const int sx = (x + off_x) % photo->width;
          const int sy = (y + off_y) % photo->height;
          const auto idx =
              3 * (static_cast<std::size_t>(sy) * static_cast<std::size_t>(photo->width) +
                   static_cast<std::size_t>(sx));
          c = {photo->rgb[idx] / 255.0, photo->rgb[idx + 1] / 255.0, photo->rgb[idx + 2] / 255.0};
          break;
        }
      }
      const double gradient =
          ((px - cx) * std::cos(light_angle) + (py - cy) * std::sin(light_angle)) / diag;
      const double vignette = 1.0 - 0.15 * (std::hypot(px - cx, py - cy) / diag);
      const double light = (1.0 + light_strength * gradient) * vignette;
      const auto idx = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                            static_cast<std::size_t>(x));
      image.rgb[idx] = to_byte(c.r * light);
      image.rgb[idx + 1] = to_byte(c.g * light);
      image.rgb[idx + 2] = to_byte(c.b * light);
    }
  }
}

}  // namespace edgegrasp::sim
