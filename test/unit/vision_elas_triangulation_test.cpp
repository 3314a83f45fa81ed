// The matcher's own Delaunay triangulation of the support points (a private building block,
// hence the header from src/): it must tile the points' convex hull, as the prior needs.
#include "../../src/vision/elas_internal.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace surface_teleop
{
namespace vision
{
namespace
{
struct Tiling
{
  double area = 0.0;
  int inverted = 0;
};

Tiling tilingOf(const std::vector<SupportPoint>& points, const std::vector<elas::Triangle>& tris)
{
  Tiling t;
  for (const elas::Triangle& tri : tris)
  {
    const SupportPoint& a = points[tri.a];
    const SupportPoint& b = points[tri.b];
    const SupportPoint& c = points[tri.c];
    const double o = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
    t.inverted += o < -1e-9;
    t.area += 0.5 * std::abs(o);
  }
  return t;
}

double hullArea(const std::vector<SupportPoint>& points)
{
  std::vector<cv::Point2f> p;
  for (const SupportPoint& s : points)
  {
    p.emplace_back(s.u, s.v);
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(p, hull);
  return cv::contourArea(hull);
}

TEST(ElasTriangulation, TilesTheConvexHullOfGridAndScatteredPoints)
{
  // Given point sets like the matcher's: scattered, on the support grid, on the grid shifted
  // by sub-pixel disparities (the right image's), and grid points with border columns/rows
  const cv::Size size(400, 300);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial)
  {
    std::vector<SupportPoint> points;
    const int n = 20 + static_cast<int>(rng() % 600);
    for (int i = 0; i < n; ++i)
    {
      SupportPoint p;
      const float gu = static_cast<float>(2 + 8 * (rng() % 49));
      const float gv = static_cast<float>(2 + 8 * (rng() % 37));
      switch (trial % 4)
      {
        case 0:
          p.u = static_cast<float>(rng() % 39900) / 100.0f;
          p.v = static_cast<float>(rng() % 29900) / 100.0f;
          break;
        case 1:
          p.u = gu;
          p.v = gv;
          break;
        case 2:
          p.u = std::max(0.0f, gu - static_cast<float>(rng() % 400) / 10.0f);
          p.v = gv;
          break;
        default:
          p.u = rng() % 3 == 0 ? 0.0f : gu;
          p.v = rng() % 3 == 0 ? 0.0f : gv;
          break;
      }
      points.push_back(p);
    }
    // When triangulated
    const std::vector<elas::Triangle> tris = elas::triangulate(points, size);
    // Then the triangles, all counter-clockwise, cover the hull exactly once
    const Tiling t = tilingOf(points, tris);
    EXPECT_EQ(t.inverted, 0) << "trial " << trial;
    EXPECT_NEAR(t.area, hullArea(points), 1e-3 * hullArea(points)) << "trial " << trial;
  }
}

TEST(ElasTriangulation, SquareGridIsSplitIntoTwoTrianglesPerCell)
{
  // A 5x4 grid: its co-circular cells are a tie, either diagonal is Delaunay
  std::vector<SupportPoint> points;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 5; ++c)
    {
      points.push_back({10.0f * c, 10.0f * r, 0.0f});
    }
  }
  const std::vector<elas::Triangle> tris = elas::triangulate(points, cv::Size(100, 100));
  EXPECT_EQ(tris.size(), 2u * 4 * 3);
  EXPECT_NEAR(tilingOf(points, tris).area, 40.0 * 30.0, 1e-6);
}

TEST(ElasTriangulation, DuplicatesAndPointsOutsideTheImageAreLeftOut)
{
  const std::vector<SupportPoint> points = {{0, 0, 1},  {50, 0, 1}, {0, 50, 1},
                                            {50, 0, 2}, {-5, 5, 1}, {10, 80, 1}};
  const std::vector<elas::Triangle> tris = elas::triangulate(points, cv::Size(60, 60));
  ASSERT_EQ(tris.size(), 1u);
  for (int v : {tris[0].a, tris[0].b, tris[0].c})
  {
    EXPECT_LT(v, 3) << "the first of two duplicates is kept, outside points are not used";
  }
}

}  // namespace
}  // namespace vision
}  // namespace surface_teleop
