#include "skelnav/core/geometry.hpp"

#include <gtest/gtest.h>

namespace skelnav {
namespace {

TEST(Geometry, IndexToMmAndBackWithObliqueDirection) {
  Geometry g;
  g.dims = {10, 20, 30};
  g.spacing_mm = {0.5, 0.75, 2.0};
  g.origin_mm = {-100, 50, 7};
  // A rotation of 30 degrees about z.
  const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
  g.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  const Vec3 ijk{3.25, 7.5, 11};
  const Vec3 mm = g.index_to_mm(ijk);
  const Vec3 expected = g.origin_mm + Vec3{c * 3.25 * 0.5 - s * 7.5 * 0.75, s * 3.25 * 0.5 + c * 7.5 * 0.75, 22};
  EXPECT_NEAR(distance(mm, expected), 0, 1e-12);
  EXPECT_NEAR(distance(g.mm_to_index(mm), ijk), 0, 1e-12);
}

TEST(Geometry, LinearIndexIsXFastest) {
  Geometry g;
  g.dims = {4, 5, 6};
  EXPECT_EQ(g.linear_index(1, 2, 3), 1 + 4 * (2 + 5 * 3));
  EXPECT_EQ(g.ijk_of(g.linear_index(3, 4, 5)), (Index3{3, 4, 5}));
}

}  // namespace
}  // namespace skelnav
