#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "edgegrasp/sim/rng.hpp"
#include "edgegrasp/sim/scene.hpp"

namespace s = edgegrasp::sim;

namespace {

s::SceneConfig clutter_config() {
  s::SceneConfig c;
  c.min_objects = 5;
  c.max_objects = 10;
  return c;
}

const s::SceneObject& object_of(const s::Scene& scene, const s::GraspRect& g) {
  return scene.objects.at(static_cast<std::size_t>(g.object_id - 1));
}

bool object_contains(const s::SceneObject& obj, s::Vec2 p) {
  return std::any_of(obj.parts.begin(), obj.parts.end(),
                     [&](const s::ConvexPolygon& part) { return s::contains(part, p); });
}

// Extent of the object along the line through p in direction d (first entry to last exit).
double chord(const s::SceneObject& obj, s::Vec2 p, s::Vec2 d) {
  double lo = 1e300, hi = -1e300;
  for (const auto& part : obj.parts) {
    if (auto c = s::clip_line(part, p, d)) {
      lo = std::min(lo, c->t_in);
      hi = std::max(hi, c->t_out);
    }
  }
  return hi > lo ? hi - lo : 0.0;
}

constexpr int kScenes = 12;  // ~1 s each without sanitizers; the dev preset is ~10x slower

}  // namespace

TEST(SceneGenerator, SameSeed_GivesIdenticalScenes) {
  const auto a = s::generate_scene(clutter_config(), 1234);
  const auto b = s::generate_scene(clutter_config(), 1234);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  EXPECT_EQ(a.mask.labels, b.mask.labels);
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_EQ(a.grasps[i].centre.x, b.grasps[i].centre.x);
    EXPECT_EQ(a.grasps[i].angle, b.grasps[i].angle);
    EXPECT_EQ(a.grasps[i].object_id, b.grasps[i].object_id);
  }
}

TEST(SceneGenerator, DifferentSeeds_GiveDifferentScenes) {
  const auto a = s::generate_scene(clutter_config(), s::derive_seed(5, 0));
  const auto b = s::generate_scene(clutter_config(), s::derive_seed(5, 1));
  EXPECT_NE(a.image.rgb, b.image.rgb);
}

TEST(SceneGenerator, ObjectCount_StaysInRangeAndMaskUsesTheirIds) {
  auto config = clutter_config();
  for (int i = 0; i < kScenes; ++i) {
    const auto scene = s::generate_scene(config, s::derive_seed(9, static_cast<std::uint64_t>(i)));
    // Placement may give up on an object that cannot fit, never add one.
    EXPECT_LE(static_cast<int>(scene.objects.size()), config.max_objects);
    EXPECT_GE(static_cast<int>(scene.objects.size()), 1);
    std::set<int> ids;
    for (auto v : scene.mask.labels) ids.insert(v);
    for (int id : ids) EXPECT_LE(id, static_cast<int>(scene.objects.size()));
    EXPECT_EQ(scene.image.rgb.size(), 3U * 320U * 240U);
  }
}

TEST(SceneGenerator, Grasps_AreInsideTheImageAndOnTheirVisibleObject) {
  int total = 0;
  for (int i = 0; i < kScenes; ++i) {
    const auto scene =
        s::generate_scene(clutter_config(), s::derive_seed(3, static_cast<std::uint64_t>(i)));
    for (const auto& g : scene.grasps) {
      ++total;
      for (const auto& c : g.corners()) {
        EXPECT_GE(c.x, 0.0);
        EXPECT_GE(c.y, 0.0);
        EXPECT_LE(c.x, 319.0);
        EXPECT_LE(c.y, 239.0);
      }
      EXPECT_TRUE(object_contains(object_of(scene, g), g.centre));
      // No other object lies in the closing region, so the centre pixel shows this object.
      const auto px =
          static_cast<std::size_t>(g.centre.y) * 320U + static_cast<std::size_t>(g.centre.x);
      EXPECT_EQ(scene.mask.labels[px], g.object_id);
      EXPECT_GE(g.angle, -std::numbers::pi / 2);
      EXPECT_LT(g.angle, std::numbers::pi / 2);
    }
  }
  EXPECT_GT(total, 10 * kScenes);  // clutter scenes carry many grasps
}

TEST(SceneGenerator, Grasps_AreAntipodalAndFitTheGripper) {
  // Given each grasp, the object's chord along the opening through its centre is the opening
  // minus the two margins, and the chords half a plate to either side are about as long
  // (the plates rest on faces); the opening never exceeds the gripper's.
  const auto config = clutter_config();
  for (int i = 0; i < kScenes; ++i) {
    const auto scene = s::generate_scene(config, s::derive_seed(4, static_cast<std::uint64_t>(i)));
    for (const auto& g : scene.grasps) {
      const s::Vec2 d{std::cos(g.angle), std::sin(g.angle)};
      const s::Vec2 across{-d.y, d.x};
      const auto& obj = object_of(scene, g);
      const double len = chord(obj, g.centre - 200.0 * d, d);
      EXPECT_NEAR(len + 2.0 * config.margin_px, g.width, 1e-6);
      EXPECT_LE(g.width, config.max_opening_px);
      EXPECT_DOUBLE_EQ(g.height, config.plate_px);
      for (double side : {-0.35, 0.35}) {
        const s::Vec2 q = g.centre + (side * g.height) * across;
        EXPECT_NEAR(chord(obj, q - 200.0 * d, d), len, 0.25 * g.height + 1e-6);
      }
    }
  }
}

TEST(SceneGenerator, Grasps_PlatesAndRectangleHitNoNeighbour) {
  for (int i = 0; i < kScenes; ++i) {
    const auto scene =
        s::generate_scene(clutter_config(), s::derive_seed(6, static_cast<std::uint64_t>(i)));
    for (const auto& g : scene.grasps) {
      const auto rect = s::to_polygon(g.corners());
      for (const auto& other : scene.objects) {
        if (other.id == g.object_id) continue;
        for (const auto& part : other.parts) EXPECT_FALSE(s::intersects(rect, part));
      }
    }
  }
}

TEST(SceneGenerator, InvalidConfig_IsRejectedWithAClearError) {
  s::SceneConfig c;
  c.min_objects = 3;
  c.max_objects = 2;
  EXPECT_THROW(s::generate_scene(c, 1), std::invalid_argument);
  c = {};
  c.width = 10;
  EXPECT_THROW(s::generate_scene(c, 1), std::invalid_argument);
  c = {};
  c.max_opening_px = 4.0;
  EXPECT_THROW(s::generate_scene(c, 1), std::invalid_argument);
}

TEST(SceneConfig, ParseObjectRange_RangesAndSingleCountsOnly) {
  s::SceneConfig c;
  ASSERT_TRUE(s::parse_object_range("3-10", c));
  EXPECT_EQ(c.min_objects, 3);
  EXPECT_EQ(c.max_objects, 10);
  ASSERT_TRUE(s::parse_object_range("4", c));
  EXPECT_EQ(c.min_objects, 4);
  EXPECT_EQ(c.max_objects, 4);
  for (const char* bad : {"", "-", "3-", "-3", "a-b", "3-4x", "3 - 4", "1-2-3"}) {
    s::SceneConfig untouched;
    EXPECT_FALSE(s::parse_object_range(bad, untouched)) << bad;
    EXPECT_EQ(untouched.min_objects, s::SceneConfig{}.min_objects) << bad;
  }
}
