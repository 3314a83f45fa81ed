// Sec. 3.2 of Geiger et al. (ACCV 2010): the prior of the dense stage. The Delaunay
// triangulation of the support points gives a piecewise-planar disparity mu(u, v) (the mean of
// the prior's Gaussian), and a coarse grid gives each pixel the disparities seen nearby by the
// support points.
#include "elas_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
namespace elas
{
namespace
{
uint64_t pointKey(float u, float v)
{
  uint32_t bu;
  uint32_t bv;
  std::memcpy(&bu, &u, sizeof(bu));
  std::memcpy(&bv, &v, sizeof(bv));
  return (static_cast<uint64_t>(bu) << 32) | bv;
}

struct Vertex
{
  double x;
  double y;
};

// > 0 when a, b, c turn counter-clockwise (in the image's axes).
inline double orient(const Vertex& a, const Vertex& b, const Vertex& c)
{
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// > 0 when p is strictly inside the circumcircle of the counter-clockwise a, b, c.
inline double inCircle(const Vertex& a, const Vertex& b, const Vertex& c, const Vertex& p)
{
  const double ax = a.x - p.x, ay = a.y - p.y;
  const double bx = b.x - p.x, by = b.y - p.y;
  const double cx = c.x - p.x, cy = c.y - p.y;
  return (ax * ax + ay * ay) * (bx * cy - by * cx) - (bx * bx + by * by) * (ax * cy - ay * cx) +
         (cx * cx + cy * cy) * (ax * by - ay * bx);
}

// Incremental Delaunay triangulation (Bowyer-Watson): each point removes the triangles whose
// circumcircle holds it (a cavity grown from the triangle that contains it, across edges) and
// is joined to the cavity's boundary. Triangles are counter-clockwise; edge k is
// (v[k], v[k + 1]) and n[k] the triangle across it (-1: none). Written for a few thousand
// points inserted in raster order, which the walk from the last new triangle exploits.
class Delaunay
{
public:
  Delaunay(double width, double height)
  {
    // A super triangle around the image, dropped at the end: 1024 image sizes away, so that no
    // hull edge of the points is lost to it (checked on random, grid and collinear-border
    // point sets) while its circumcircle tests stay well within double precision.
    const double cx = 0.5 * width;
    const double cy = 0.5 * height;
    const double m = 1024.0 * std::max({width, height, 1.0});
    vertices_ = {{cx - 2.0 * m, cy - m}, {cx + 2.0 * m, cy - m}, {cx, cy + 2.0 * m}};
    Tri t{{0, 1, 2}, {-1, -1, -1}, true};
    if (orient(vertices_[0], vertices_[1], vertices_[2]) < 0.0)
    {
      std::swap(t.v[1], t.v[2]);
    }
    tris_.push_back(t);
  }

  static constexpr int kSuper = 3;

  void insert(double x, double y)
  {
    const int p = static_cast<int>(vertices_.size());
    vertices_.push_back({x, y});
    const Vertex& pv = vertices_.back();
    const int start = locate(pv);
    // The cavity: triangles whose circumcircle strictly holds p, connected to `start`.
    cavity_.clear();
    stack_.assign(1, start);
    tris_[start].mark = p;
    while (!stack_.empty())
    {
      const int t = stack_.back();
      stack_.pop_back();
      cavity_.push_back(t);
      for (int k = 0; k < 3; ++k)
      {
        const int nb = tris_[t].n[k];
        if (nb >= 0 && tris_[nb].mark != p && circleHolds(nb, pv))
        {
          tris_[nb].mark = p;
          stack_.push_back(nb);
        }
      }
    }
    // Its boundary edges, each joined to p.
    boundary_.clear();
    for (const int t : cavity_)
    {
      for (int k = 0; k < 3; ++k)
      {
        const int nb = tris_[t].n[k];
        if (nb < 0 || tris_[nb].mark != p)
        {
          boundary_.push_back({tris_[t].v[k], tris_[t].v[(k + 1) % 3], nb});
        }
      }
    }
    for (const int t : cavity_)
    {
      tris_[t].alive = false;
      free_.push_back(t);
    }
    first_of_.clear();
    for (const Edge& e : boundary_)
    {
      const int t = newTriangle({e.a, e.b, p});
      if (e.outside >= 0)
      {
        // Found by its vertices (b, a): the slot of a removed triangle may already hold a new
        // one, so the old index would be ambiguous.
        Tri& o = tris_[e.outside];
        for (int k = 0; k < 3; ++k)
        {
          if (o.v[k] == e.b && o.v[(k + 1) % 3] == e.a)
          {
            o.n[k] = t;
          }
        }
      }
      tris_[t].n[0] = e.outside;
      first_of_.push_back({e.a, t});
      last_ = t;
    }
    // The new triangles (a, b, p) around p: edge 1 (b, p) borders the one starting at b, edge
    // 2 (p, a) the one ending at a.
    for (const auto& [a, t] : first_of_)
    {
      const int b = tris_[t].v[1];
      for (const auto& [a2, t2] : first_of_)
      {
        if (a2 == b)
        {
          tris_[t].n[1] = t2;
          tris_[t2].n[2] = t;
        }
      }
      (void)a;
    }
  }

  // Triangles of the inserted points only (vertex ids from kSuper on).
  template <typename Emit>
  void forEachTriangle(Emit&& emit) const
  {
    for (const Tri& t : tris_)
    {
      if (t.alive && t.v[0] >= kSuper && t.v[1] >= kSuper && t.v[2] >= kSuper)
      {
        emit(t.v[0] - kSuper, t.v[1] - kSuper, t.v[2] - kSuper);
      }
    }
  }

private:
  struct Tri
  {
    int v[3];
    int n[3];
    bool alive;
    int mark = -1;
  };
  struct Edge
  {
    int a, b, outside;
  };

  bool circleHolds(int t, const Vertex& p) const
  {
    const Tri& tri = tris_[t];
    return inCircle(vertices_[tri.v[0]], vertices_[tri.v[1]], vertices_[tri.v[2]], p) > 0.0;
  }

  int newTriangle(std::array<int, 3> v)
  {
    Tri t{{v[0], v[1], v[2]}, {-1, -1, -1}, true};
    if (!free_.empty())
    {
      const int i = free_.back();
      free_.pop_back();
      tris_[i] = t;
      return i;
    }
    tris_.push_back(t);
    return static_cast<int>(tris_.size()) - 1;
  }

  // A triangle that holds p (inside or on an edge): walk from the last new one towards p; a
  // scan of all when the walk cycles (only on degenerate input).
  int locate(const Vertex& p) const
  {
    int t = last_ >= 0 && tris_[last_].alive ? last_ : firstAlive();
    for (size_t steps = 0; steps < tris_.size() + 3; ++steps)
    {
      const Tri& tri = tris_[t];
      int next = -1;
      for (int k = 0; k < 3 && next < 0; ++k)
      {
        if (orient(vertices_[tri.v[k]], vertices_[tri.v[(k + 1) % 3]], p) < 0.0 && tri.n[k] >= 0)
        {
          next = tri.n[k];
        }
      }
      if (next < 0)
      {
        return t;
      }
      t = next;
    }
    for (size_t i = 0; i < tris_.size(); ++i)
    {
      if (tris_[i].alive && circleHolds(static_cast<int>(i), p))
      {
        return static_cast<int>(i);
      }
    }
    return firstAlive();
  }

  int firstAlive() const
  {
    for (size_t i = 0; i < tris_.size(); ++i)
    {
      if (tris_[i].alive)
      {
        return static_cast<int>(i);
      }
    }
    return 0;
  }

  std::vector<Vertex> vertices_;
  std::vector<Tri> tris_;
  std::vector<int> free_;
  std::vector<int> cavity_;
  std::vector<int> stack_;
  std::vector<Edge> boundary_;
  std::vector<std::pair<int, int>> first_of_;
  int last_ = -1;
};

}  // namespace

std::vector<Triangle> triangulate(const std::vector<SupportPoint>& points, cv::Size size)
{
  std::vector<Triangle> triangles;
  if (points.size() < 3)
  {
    return triangles;
  }
  // Points outside the image are left out; duplicates keep the first point.
  Delaunay delaunay(size.width, size.height);
  std::unordered_map<uint64_t, int> seen;
  seen.reserve(points.size() * 2);
  std::vector<int> original;  // inserted vertex -> index into points
  original.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
  {
    const SupportPoint& p = points[i];
    if (p.u < 0.0f || p.v < 0.0f || p.u >= size.width || p.v >= size.height)
    {
      continue;
    }
    if (seen.emplace(pointKey(p.u, p.v), static_cast<int>(i)).second)
    {
      delaunay.insert(p.u, p.v);
      original.push_back(static_cast<int>(i));
    }
  }
  delaunay.forEachTriangle(
      [&](int a, int b, int c) {
        triangles.push_back({original[a], original[b], original[c]});
      });
  return triangles;
}

void rasterizePrior(const std::vector<SupportPoint>& points, const std::vector<Triangle>& triangles,
                    cv::Size size, cv::Mat* prior)
{
  prior->create(size, CV_32F);
  prior->setTo(kInvalidDisparity);
  // Shared edges: spans are widened by a hair so that rounding never leaves a pixel between
  // two triangles; the pixel then gets either plane, both exact on the edge.
  constexpr double kEps = 1e-4;
  for (const Triangle& t : triangles)
  {
    const SupportPoint* p[3] = {&points[t.a], &points[t.b], &points[t.c]};
    // Plane d = a u + b v + c through the three vertices (Cramer's rule).
    const double u0 = p[0]->u, v0 = p[0]->v, d0 = p[0]->d;
    const double u1 = p[1]->u - u0, v1 = p[1]->v - v0, d1 = p[1]->d - d0;
    const double u2 = p[2]->u - u0, v2 = p[2]->v - v0, d2 = p[2]->d - d0;
    const double det = u1 * v2 - u2 * v1;
    if (std::abs(det) < 1e-9)
    {
      continue;
    }
    const double a = (d1 * v2 - d2 * v1) / det;
    const double b = (u1 * d2 - u2 * d1) / det;
    const double c = d0 - a * u0 - b * v0;

    const double v_min = std::min({p[0]->v, p[1]->v, p[2]->v});
    const double v_max = std::max({p[0]->v, p[1]->v, p[2]->v});
    const int y_begin = std::max(0, static_cast<int>(std::ceil(v_min - kEps)));
    const int y_end = std::min(size.height - 1, static_cast<int>(std::floor(v_max + kEps)));
    // The edges as u(y) = u_at + slope (y - v_at) over [lo, hi]; horizontal ones add their
    // two ends to the rows they lie on.
    struct Edge
    {
      double lo, hi, v_at, u_at, slope, u_other;
      bool horizontal;
    };
    Edge edges[3];
    for (int e = 0; e < 3; ++e)
    {
      const SupportPoint* s = p[e];
      const SupportPoint* f = p[(e + 1) % 3];
      Edge& edge = edges[e];
      edge.lo = std::min(s->v, f->v);
      edge.hi = std::max(s->v, f->v);
      edge.horizontal = edge.hi - edge.lo < 1e-9;
      edge.v_at = s->v;
      edge.u_at = s->u;
      edge.u_other = f->u;
      edge.slope = edge.horizontal ? 0.0 : (f->u - s->u) / static_cast<double>(f->v - s->v);
    }
    for (int y = y_begin; y <= y_end; ++y)
    {
      // The row's span is the extent of its crossings with the three edges.
      double x_lo = size.width;
      double x_hi = -1.0;
      for (const Edge& edge : edges)
      {
        if (y < edge.lo - kEps || y > edge.hi + kEps)
        {
          continue;
        }
        if (edge.horizontal)
        {
          x_lo = std::min(x_lo, std::min(edge.u_at, edge.u_other));
          x_hi = std::max(x_hi, std::max(edge.u_at, edge.u_other));
          continue;
        }
        const double yc = std::clamp<double>(y, edge.lo, edge.hi);
        const double x = edge.u_at + edge.slope * (yc - edge.v_at);
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
      }
      const int x_begin = std::max(0, static_cast<int>(std::ceil(x_lo - kEps)));
      const int x_end = std::min(size.width - 1, static_cast<int>(std::floor(x_hi + kEps)));
      float* row = prior->ptr<float>(y);
      const float af = static_cast<float>(a);
      const float base = static_cast<float>(b * y + c);
      for (int x = x_begin; x <= x_end; ++x)
      {
        row[x] = af * static_cast<float>(x) + base;
      }
    }
  }
}

void buildCandidateGrid(const std::vector<SupportPoint>& points, cv::Size size,
                        const ElasConfig& config, CandidateGrid* grid)
{
  grid->cell_px = config.grid_size_px;
  grid->cols = (size.width + grid->cell_px - 1) / grid->cell_px;
  grid->rows = (size.height + grid->cell_px - 1) / grid->cell_px;
  const int cells = grid->cols * grid->rows;
  const int range = config.disp_max_px - config.disp_min_px + 1;
  std::vector<char> mark(static_cast<size_t>(cells) * range, 0);
  for (const SupportPoint& p : points)
  {
    const int col = std::clamp(static_cast<int>(p.u) / grid->cell_px, 0, grid->cols - 1);
    const int row = std::clamp(static_cast<int>(p.v) / grid->cell_px, 0, grid->rows - 1);
    const int d = static_cast<int>(std::lround(p.d));
    const int lo = std::max(config.disp_min_px, d - config.grid_disp_radius_px);
    const int hi = std::min(config.disp_max_px, d + config.grid_disp_radius_px);
    for (int r = std::max(0, row - 1); r <= std::min(grid->rows - 1, row + 1); ++r)
    {
      for (int c = std::max(0, col - 1); c <= std::min(grid->cols - 1, col + 1); ++c)
      {
        char* cell = &mark[static_cast<size_t>(r * grid->cols + c) * range];
        for (int k = lo; k <= hi; ++k)
        {
          cell[k - config.disp_min_px] = 1;
        }
      }
    }
  }
  grid->offsets.resize(cells + 1);
  grid->disparities.clear();
  for (int i = 0; i < cells; ++i)
  {
    grid->offsets[i] = static_cast<int>(grid->disparities.size());
    const char* cell = &mark[static_cast<size_t>(i) * range];
    for (int k = 0; k < range; ++k)
    {
      if (cell[k])
      {
        grid->disparities.push_back(static_cast<int16_t>(k + config.disp_min_px));
      }
    }
  }
  grid->offsets[cells] = static_cast<int>(grid->disparities.size());
}

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
