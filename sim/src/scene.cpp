#include "edgegrasp/sim/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "edgegrasp/sim/grasp_sampler.hpp"
#include "edgegrasp/sim/shapes.hpp"
#include "table_texture.hpp"

namespace edgegrasp::sim {

namespace {

constexpr int kMaxPlacementTries = 30;
constexpr double kShadowPenumbraPx = 5.0;

void validate(const SceneConfig& c) {
  if (c.width < 64 || c.height < 64 || c.width > 4096 || c.height > 4096) {
    throw std::invalid_argument("scene size must be within 64..4096 pixels per side, got " +
                                std::to_string(c.width) + "x" + std::to_string(c.height));
  }
  if (c.min_objects < 1 || c.max_objects < c.min_objects || c.max_objects > 250) {
    throw std::invalid_argument("object count range must satisfy 1 <= min <= max <= 250, got " +
                                std::to_string(c.min_objects) + "-" +
                                std::to_string(c.max_objects));
  }
  if (!(c.plate_px > 0.0) || !(c.max_opening_px > 2.0 * c.margin_px + 3.0) || c.margin_px < 0.0) {
    throw std::invalid_argument("gripper geometry must have plate > 0 and opening > 2*margin+3");
  }
  for (const RgbImage& t : c.table_textures) {
    if (t.width <= 0 || t.height <= 0 ||
        t.rgb.size() !=
            3 * static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height)) {
      throw std::invalid_argument("a table texture's pixel buffer does not match its size");
    }
  }
}

ShapeKind random_kind(Rng& rng) {
  const double u = rng.uniform();
  if (u < 0.25) return ShapeKind::kBox;
  if (u < 0.45) return ShapeKind::kCylinder;
  if (u < 0.65) return ShapeKind::kBar;
  if (u < 0.80) return ShapeKind::kLShape;
  return ShapeKind::kPolygon;
}

double union_distance(const SceneObject& obj, Vec2 p) {
  double d = 1e300;
  for (const ConvexPolygon& part : obj.parts) d = std::min(d, signed_distance(part, p));
  return d;
}

bool union_contains(const SceneObject& obj, Vec2 p) {
  return std::any_of(obj.parts.begin(), obj.parts.end(),
                     [&](const ConvexPolygon& part) { return contains(part, p); });
}

Box2 object_bounds(const SceneObject& obj) {
  Box2 b = bounds(obj.parts.front());
  for (const ConvexPolygon& part : obj.parts) {
    const Box2 pb = bounds(part);
    b = {std::min(b.min_x, pb.min_x), std::min(b.min_y, pb.min_y), std::max(b.max_x, pb.max_x),
         std::max(b.max_y, pb.max_y)};
  }
  return b;
}

Vec2 object_centre(const SceneObject& obj) {
  const Box2 b = object_bounds(obj);
  return {0.5 * (b.min_x + b.max_x), 0.5 * (b.min_y + b.max_y)};
}

// Places objects so that each stays mostly inside the image and none hides another's centre
// (partial occlusion only).
std::vector<SceneObject> place_objects(const SceneConfig& config, int count, Rng& rng) {
  std::vector<SceneObject> objects;
  for (int i = 0; i < count; ++i) {
    for (int attempt = 0; attempt < kMaxPlacementTries; ++attempt) {
      const Vec2 centre{rng.uniform(0.12, 0.88) * config.width,
                        rng.uniform(0.12, 0.88) * config.height};
      SceneObject obj = make_object(random_kind(rng), centre, config.max_opening_px, rng);
      const Box2 b = object_bounds(obj);
      if (b.min_x < -4.0 || b.min_y < -4.0 || b.max_x > config.width + 3.0 ||
          b.max_y > config.height + 3.0) {
        continue;
      }
      const Vec2 c = object_centre(obj);
      const bool hides = std::any_of(objects.begin(), objects.end(), [&](const SceneObject& o) {
        return union_contains(obj, object_centre(o)) || union_contains(o, c);
      });
      if (hides) continue;
      obj.id = static_cast<int>(objects.size()) + 1;
      objects.push_back(std::move(obj));
      break;
    }
  }
  return objects;
}

struct Pixel {
  std::uint8_t* p;
  void scale(double f) {
    for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::clamp(p[k] * f, 0.0, 255.0));
  }
  void blend(double r, double g, double b, double alpha) {
    const double c[3] = {r, g, b};
    for (int k = 0; k < 3; ++k) {
      p[k] = static_cast<std::uint8_t>(std::clamp(p[k] + (c[k] - p[k]) * alpha, 0.0, 255.0));
    }
  }
};

struct Lighting {
  Vec2 shadow_offset;  // where a point's shadow falls, pixels
  double shadow_strength;
};

struct Look {
  int texture;  // 0 plain, 1 stripes, 2 mottled
  double stripe_freq;
  double stripe_angle;
  std::uint64_t salt;
};

// Brightness of an object's surface at p (1 = its base colour), from its kind's shape seen from
// above: flat tops with a bevelled rim, cylinder lids with a rim ring, round bars shaded across.
double surface_shade(const SceneObject& obj, Vec2 p, double inside_depth, const Look& look,
                     Vec2 light_dir) {
  double shade = 1.0;
  switch (obj.kind) {
    case ShapeKind::kCylinder: {
      const Vec2 c = object_centre(obj);
      const double radius = 0.5 * (object_bounds(obj).max_x - object_bounds(obj).min_x);
      const double r = std::hypot(p.x - c.x, p.y - c.y) / std::max(radius, 1.0);
      shade = 0.9 + 0.1 * std::cos(r * std::numbers::pi * 0.5);
      if (inside_depth < 2.5)
        shade *= 0.7;  // rim
      else if (inside_depth < 4.5)
        shade *= 1.15;  // lip highlight
      const Vec2 hl = c + (0.35 * radius) * light_dir;
      shade += 0.3 * std::exp(-std::pow(std::hypot(p.x - hl.x, p.y - hl.y) / (0.3 * radius), 2.0));
      break;
    }
    case ShapeKind::kBar: {
      // Round profile of a pen: brightest along the axis, ~4 px (a bar's half thickness) in.
      shade = 0.55 + 0.45 * std::sqrt(std::clamp(inside_depth / 4.0, 0.0, 1.0));
      break;
    }
    default: {
      shade = 1.0 + 0.08 * dot(p - object_centre(obj), light_dir) / 40.0;
      if (inside_depth < 2.0) shade *= 0.75 + 0.1 * inside_depth;
      break;
    }
  }
  switch (look.texture) {
    case 1: {
      const double along = p.x * std::cos(look.stripe_angle) + p.y * std::sin(look.stripe_angle);
      shade *= std::sin(along * look.stripe_freq) > 0.3 ? 0.8 : 1.0;
      break;
    }
    case 2:
      shade *= 0.85 + 0.3 * fractal_noise(p.x, p.y, 6.0, look.salt);
      break;
    default:
      break;
  }
  return shade;
}

void render(const SceneConfig& config, const Lighting& light, std::span<const SceneObject> objects,
            Rng& rng, Scene& scene) {
  const int w = config.width;
  const int h = config.height;
  const double off_len = std::hypot(light.shadow_offset.x, light.shadow_offset.y);
  const Vec2 light_dir{-light.shadow_offset.x / off_len, -light.shadow_offset.y / off_len};
  for (const SceneObject& obj : objects) {
    const Look look{rng.uniform_int(0, 2), rng.uniform(0.3, 0.9),
                    rng.uniform(0.0, std::numbers::pi), rng.next_u64()};
    const Box2 b = object_bounds(obj);
    const double pad = off_len + kShadowPenumbraPx + 2.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(b.min_x - pad)));
    const int y0 = std::max(0, static_cast<int>(std::floor(b.min_y - pad)));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(b.max_x + pad)));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(b.max_y + pad)));
    // Soft shadow onto the table and the objects below, then the object itself.
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2 p{x + 0.5, y + 0.5};
        const double sd = union_distance(obj, p - light.shadow_offset);
        const double t = std::clamp((sd + 1.0) / kShadowPenumbraPx, 0.0, 1.0);
        const double dark = light.shadow_strength * (1.0 - t * t * (3.0 - 2.0 * t));
        if (dark > 0.0) {
          const auto idx = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(x));
          Pixel{&scene.image.rgb[idx]}.scale(1.0 - dark);
        }
      }
    }
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2 p{x + 0.5, y + 0.5};
        const double sd = union_distance(obj, p);
        const double coverage = std::clamp(0.5 - sd, 0.0, 1.0);  // 1-pixel anti-aliased edge
        if (coverage <= 0.0) continue;
        const double shade = surface_shade(obj, p, -sd, look, light_dir);
        const auto pix =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        Pixel{&scene.image.rgb[3 * pix]}.blend(obj.colour[0] * shade, obj.colour[1] * shade,
                                               obj.colour[2] * shade, coverage);
        if (coverage >= 0.5) scene.mask.labels[pix] = static_cast<std::uint8_t>(obj.id);
      }
    }
  }
  // Sensor noise: the sum of two uniforms, +-4 levels, triangular around 0.
  for (std::uint8_t& v : scene.image.rgb) {
    const double n = 4.0 * (rng.uniform() + rng.uniform() - 1.0);
    v = static_cast<std::uint8_t>(std::clamp(std::lround(v + n), 0L, 255L));
  }
}

}  // namespace

Scene generate_scene(const SceneConfig& config, std::uint64_t seed) {
  validate(config);
  Rng rng(seed);
  Scene scene;
  const auto pixels =
      static_cast<std::size_t>(config.width) * static_cast<std::size_t>(config.height);
  scene.image = {config.width, config.height, std::vector<std::uint8_t>(3 * pixels)};
  scene.mask = {config.width, config.height, std::vector<std::uint8_t>(pixels, 0)};
  draw_table(config, rng, scene.image);

  const int count = rng.uniform_int(config.min_objects, config.max_objects);
  scene.objects = place_objects(config, count, rng);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    auto grasps = sample_grasps(scene.objects, i, config, rng);
    scene.grasps.insert(scene.grasps.end(), grasps.begin(), grasps.end());
  }
  const double light_angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double light_len = rng.uniform(3.0, 8.0);
  const Lighting light{{light_len * std::cos(light_angle), light_len * std::sin(light_angle)},
                       rng.uniform(0.25, 0.5)};
  render(config, light, scene.objects, rng, scene);
  return scene;
}

bool parse_object_range(std::string_view text, SceneConfig& config) {
  const auto dash = text.find('-');
  const std::string_view a = text.substr(0, dash);
  const std::string_view b = dash == std::string_view::npos ? a : text.substr(dash + 1);
  int lo = 0, hi = 0;
  const auto ra = std::from_chars(a.data(), a.data() + a.size(), lo);
  const auto rb = std::from_chars(b.data(), b.data() + b.size(), hi);
  if (a.empty() || b.empty() || ra.ec != std::errc{} || rb.ec != std::errc{} ||
      ra.ptr != a.data() + a.size() || rb.ptr != b.data() + b.size()) {
    return false;
  }
  config.min_objects = lo;
  config.max_objects = hi;
  return true;
}

}  // namespace edgegrasp::sim
