#pragma once
// Table-top backgrounds: procedural textures, or a tiled crop of a natural image.
#include "edgegrasp/sim/image.hpp"
#include "edgegrasp/sim/rng.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace edgegrasp::sim {

// Fills image (already sized by config) with a table texture lit by a soft gradient.
void draw_table(const SceneConfig& config, Rng& rng, RgbImage& image);

// Smooth value noise in [0, 1) on a lattice of `cell` pixels, seeded by `salt`.
double value_noise(double x, double y, double cell, std::uint64_t salt);
// Four octaves of value noise, in [0, 1).
double fractal_noise(double x, double y, double cell, std::uint64_t salt);

}  // namespace edgegrasp::sim
