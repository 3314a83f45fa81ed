// Sec. 3.1 of Geiger et al. (ACCV 2010): support points, robustly matched pixels on a regular
// grid that span the piecewise-planar prior of the dense stage.
#include "elas_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
constexpr int kSupportOffsets[5][2] = {{0, 0}, {-2, -2}, {2, -2}, {-2, 2}, {2, 2}};

// Best disparity of pixel (u, v) of `reference` over the whole range, or -1 when it is not
// unique (best >= support_ratio x second best, the second taken more than 1 px away).
// Sub-pixel by an equiangular fit, the natural shape of an L1 cost around its minimum.
float matchSupport(const DescriptorImage& reference, const DescriptorImage& partner,
                   bool reference_is_left, int u, int v, const ElasConfig& config,
                   std::vector<int>* costs)
{
  const int margin = kSupportRadius;
  const int d_max = reference_is_left
                        ? std::min(config.disp_max_px, u - margin)
                        : std::min(config.disp_max_px, partner.width - 1 - margin - u);
  const int d_min = config.disp_min_px;
  if (d_max - d_min < 2)
  {
    return -1.0f;
  }
  // Costs of the whole range, indexed in the order of the partner's descriptors in memory: d
  // ascending for a right reference (partner at u + d), descending for a left one.
  const int n = d_max - d_min + 1;
  costs->resize(n);
  int* run_costs = costs->data();
  for (int k = 0; k < 5; ++k)
  {
    const int uk = u + kSupportOffsets[k][0];
    const int vk = v + kSupportOffsets[k][1];
    const uint8_t* ref = reference.at(uk, vk);
    const uint8_t* run =
        reference_is_left ? partner.at(uk - d_max, vk) : partner.at(uk + d_min, vk);
    if (k == 0)
    {
      descriptorDistances<false>(ref, run, n, run_costs);
    }
    else
    {
      descriptorDistances<true>(ref, run, n, run_costs);
    }
  }
  // Arg-min over the packed (cost << 16 | index), branch-free (support costs are < 2^15).
  uint32_t packed_best = UINT32_MAX;
  for (int i = 0; i < n; ++i)
  {
    packed_best = std::min(packed_best, (static_cast<uint32_t>(run_costs[i]) << 16) | i);
  }
  const int bi = static_cast<int>(packed_best & 0xFFFF);
  const int best = run_costs[bi];
  int second = std::numeric_limits<int>::max();
  for (int i = 0; i < bi - 1; ++i)
  {
    second = std::min(second, run_costs[i]);
  }
  for (int i = bi + 2; i < n; ++i)
  {
    second = std::min(second, run_costs[i]);
  }
  if (second == std::numeric_limits<int>::max() ||
      static_cast<double>(best) >= config.support_ratio * second)
  {
    return -1.0f;
  }
  float d_sub = static_cast<float>(reference_is_left ? d_max - bi : d_min + bi);
  if (bi > 0 && bi < n - 1)
  {
    // Index i + 1 is disparity d - 1 for a left reference, d + 1 for a right one.
    const int c_minus = reference_is_left ? run_costs[bi + 1] : run_costs[bi - 1];
    const int c_plus = reference_is_left ? run_costs[bi - 1] : run_costs[bi + 1];
    const int slope = std::max(c_minus, c_plus) - best;
    if (slope > 0)
    {
      d_sub += 0.5f * static_cast<float>(c_minus - c_plus) / static_cast<float>(slope);
    }
  }
  return d_sub;
}

// The support grid: one disparity (or kInvalidDisparity) per candidate position.
struct SupportGrid
{
  int cols = 0;
  int rows = 0;
  int u0 = 0;
  int v0 = 0;
  int step = 1;
  std::vector<float> d;

  float& at(int c, int r)
  {
    return d[r * cols + c];
  }
};

void removeInconsistent(const ElasConfig& config, SupportGrid* grid)
{
  const int w = config.incon_window_cells;
  std::vector<char> remove(grid->d.size(), 0);
  for (int r = 0; r < grid->rows; ++r)
  {
    for (int c = 0; c < grid->cols; ++c)
    {
      const float d = grid->at(c, r);
      if (!isValidDisparity(d))
      {
        continue;
      }
      int support = 0;
      for (int rr = std::max(0, r - w); rr <= std::min(grid->rows - 1, r + w); ++rr)
      {
        for (int cc = std::max(0, c - w); cc <= std::min(grid->cols - 1, c + w); ++cc)
        {
          const float dn = grid->at(cc, rr);
          support += isValidDisparity(dn) && std::abs(dn - d) <= config.incon_threshold_px;
        }
      }
      // The point itself was counted.
      remove[r * grid->cols + c] = support - 1 < config.incon_min_support;
    }
  }
  for (size_t i = 0; i < remove.size(); ++i)
  {
    if (remove[i])
    {
      grid->d[i] = kInvalidDisparity;
    }
  }
}

// In place and in scan order on purpose: along a run of equal disparities every point whose
// kept neighbours are both close goes, so the run keeps one point every redun_max_dist_cells,
// which bounds the size of the triangles of the prior.
void removeRedundant(const ElasConfig& config, SupportGrid* grid)
{
  const int max_dist = config.redun_max_dist_cells;
  auto similar_neighbour = [&](int c, int r, int dc, int dr, float d)
  {
    for (int k = 1; k <= max_dist; ++k)
    {
      const int cc = c + k * dc;
      const int rr = r + k * dr;
      if (cc < 0 || rr < 0 || cc >= grid->cols || rr >= grid->rows)
      {
        return false;
      }
      const float dn = grid->at(cc, rr);
      if (isValidDisparity(dn))
      {
        return std::abs(dn - d) <= config.redun_threshold_px;
      }
    }
    return false;
  };
  for (int r = 0; r < grid->rows; ++r)
  {
    for (int c = 0; c < grid->cols; ++c)
    {
      const float d = grid->at(c, r);
      if (!isValidDisparity(d))
      {
        continue;
      }
      const bool horizontal = similar_neighbour(c, r, -1, 0, d) && similar_neighbour(c, r, 1, 0, d);
      const bool vertical = similar_neighbour(c, r, 0, -1, d) && similar_neighbour(c, r, 0, 1, d);
      if (horizontal || vertical)
      {
        grid->at(c, r) = kInvalidDisparity;
      }
    }
  }
}

}  // namespace

std::vector<SupportPoint> computeSupportPoints(const DescriptorImage& left,
                                               const DescriptorImage& right,
                                               const ElasConfig& config, int threads)
{
  const int margin = kSupportRadius;
  SupportGrid grid;
  grid.step = config.candidate_step_px;
  grid.u0 = margin;
  grid.v0 = margin;
  grid.cols = (left.width - 2 * margin - 1) / grid.step + 1;
  grid.rows = (left.height - 2 * margin - 1) / grid.step + 1;
  if (grid.cols <= 0 || grid.rows <= 0)
  {
    return {};
  }
  grid.d.assign(static_cast<size_t>(grid.cols) * grid.rows, kInvalidDisparity);

  const int min_texture = config.support_texture * kDescriptorBytes;
  const int bands = std::max(1, std::min(threads, grid.rows));
  parallelTasks(
      threads, bands,
      [&](int band)
      {
        std::vector<int> costs;
        for (int r = grid.rows * band / bands; r < grid.rows * (band + 1) / bands; ++r)
        {
          const int v = grid.v0 + r * grid.step;
          for (int c = 0; c < grid.cols; ++c)
          {
            const int u = grid.u0 + c * grid.step;
            if (left.textureAt(u, v) < min_texture)
            {
              continue;
            }
            const float d_left = matchSupport(left, right, true, u, v, config, &costs);
            if (!isValidDisparity(d_left))
            {
              continue;
            }
            const int u_right = u - static_cast<int>(std::lround(d_left));
            if (u_right < margin)
            {
              continue;
            }
            const float d_right = matchSupport(right, left, false, u_right, v, config, &costs);
            if (!isValidDisparity(d_right) || std::abs(d_right - d_left) > config.lr_threshold_px)
            {
              continue;
            }
            grid.at(c, r) = d_left;
          }
        }
      });

  removeInconsistent(config, &grid);
  removeRedundant(config, &grid);

  std::vector<SupportPoint> points;
  for (int r = 0; r < grid.rows; ++r)
  {
    for (int c = 0; c < grid.cols; ++c)
    {
      const float d = grid.at(c, r);
      if (isValidDisparity(d))
      {
        points.push_back({static_cast<float>(grid.u0 + c * grid.step),
                          static_cast<float>(grid.v0 + r * grid.step), d});
      }
    }
  }
  return points;
}

void addBorderSupport(cv::Size size, int column_band_px, std::vector<SupportPoint>* points)
{
  if (points->empty())
  {
    return;
  }
  const float right_u = static_cast<float>(size.width - 1);
  const float bottom_v = static_cast<float>(size.height - 1);
  // Rows: the leftmost and rightmost point of each row.
  std::vector<int> leftmost(size.height, -1);
  std::vector<int> rightmost(size.height, -1);
  // Column bands: the topmost and bottommost point of each band.
  const int bands = (size.width + column_band_px - 1) / column_band_px;
  std::vector<int> topmost(bands, -1);
  std::vector<int> bottommost(bands, -1);
  const std::vector<SupportPoint>& p = *points;
  for (size_t i = 0; i < p.size(); ++i)
  {
    const int v = std::clamp(static_cast<int>(p[i].v), 0, size.height - 1);
    const int band = std::clamp(static_cast<int>(p[i].u) / column_band_px, 0, bands - 1);
    if (leftmost[v] < 0 || p[i].u < p[leftmost[v]].u)
    {
      leftmost[v] = static_cast<int>(i);
    }
    if (rightmost[v] < 0 || p[i].u > p[rightmost[v]].u)
    {
      rightmost[v] = static_cast<int>(i);
    }
    if (topmost[band] < 0 || p[i].v < p[topmost[band]].v)
    {
      topmost[band] = static_cast<int>(i);
    }
    if (bottommost[band] < 0 || p[i].v > p[bottommost[band]].v)
    {
      bottommost[band] = static_cast<int>(i);
    }
  }
  std::vector<SupportPoint> border;
  for (int v = 0; v < size.height; ++v)
  {
    if (leftmost[v] >= 0 && p[leftmost[v]].u > 0.0f)
    {
      border.push_back({0.0f, static_cast<float>(v), p[leftmost[v]].d});
    }
    if (rightmost[v] >= 0 && p[rightmost[v]].u < right_u)
    {
      border.push_back({right_u, static_cast<float>(v), p[rightmost[v]].d});
    }
  }
  for (int band = 0; band < bands; ++band)
  {
    if (topmost[band] >= 0 && p[topmost[band]].v > 0.0f)
    {
      border.push_back({p[topmost[band]].u, 0.0f, p[topmost[band]].d});
    }
    if (bottommost[band] >= 0 && p[bottommost[band]].v < bottom_v)
    {
      border.push_back({p[bottommost[band]].u, bottom_v, p[bottommost[band]].d});
    }
  }
  const float corners[4][2] = {
      {0.0f, 0.0f}, {right_u, 0.0f}, {0.0f, bottom_v}, {right_u, bottom_v}};
  for (const auto& corner : corners)
  {
    size_t nearest = 0;
    float best = std::numeric_limits<float>::max();
    for (size_t i = 0; i < p.size(); ++i)
    {
      const float du = p[i].u - corner[0];
      const float dv = p[i].v - corner[1];
      if (du * du + dv * dv < best)
      {
        best = du * du + dv * dv;
        nearest = i;
      }
    }
    border.push_back({corner[0], corner[1], p[nearest].d});
  }
  points->insert(points->end(), border.begin(), border.end());
}

std::vector<SupportPoint> toRightImage(const std::vector<SupportPoint>& left_points)
{
  std::vector<SupportPoint> right;
  right.reserve(left_points.size());
  for (const SupportPoint& p : left_points)
  {
    right.push_back({p.u - p.d, p.v, p.d});
  }
  return right;
}

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
