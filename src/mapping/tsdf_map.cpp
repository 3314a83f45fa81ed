#include "surface_teleop/mapping/tsdf_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace mapping
{
namespace
{
constexpr int kIndexBits = 21;
constexpr std::int64_t kIndexOffset = std::int64_t{1} << (kIndexBits - 1);
constexpr std::uint64_t kIndexMask = (std::uint64_t{1} << kIndexBits) - 1;

int floorDiv(double value)
{
  return static_cast<int>(std::floor(value));
}
}  // namespace

std::uint64_t packIndex(const GridIndex& index)
{
  const auto field = [](int v)
  { return static_cast<std::uint64_t>(v + kIndexOffset) & kIndexMask; };
  return field(index.x()) | field(index.y()) << kIndexBits | field(index.z()) << (2 * kIndexBits);
}

std::string validate(const TsdfMap::Config& c)
{
  std::ostringstream why;
  if (!(c.voxel_size_m > 0.0 && c.voxel_size_m <= 1.0))
    why << "voxel_size_m must be in (0, 1] m (got " << c.voxel_size_m << ")";
  else if (!(c.truncation_m >= c.voxel_size_m && c.truncation_m <= 20.0 * c.voxel_size_m))
    why << "truncation_m must be within 1 and 20 voxel sizes (got " << c.truncation_m << " m for "
        << c.voxel_size_m << " m voxels)";
  else if (!(c.min_depth_m > 0.0 && c.max_depth_m > c.min_depth_m && c.max_depth_m <= 100.0))
    why << "min_depth_m and max_depth_m must satisfy 0 < min < max <= 100 m (got " << c.min_depth_m
        << ", " << c.max_depth_m << ")";
  else if (!(c.full_weight_depth_m > 0.0))
    why << "full_weight_depth_m must be > 0 (got " << c.full_weight_depth_m << ")";
  else if (!(c.max_weight >= 1.0f && c.max_weight <= 1e6f))
    why << "max_weight must be in [1, 1e6] (got " << c.max_weight << ")";
  else if (!(c.max_depth_step_ratio >= 0.0 && c.max_depth_step_ratio <= 1.0))
    why << "max_depth_step_ratio must be in [0, 1] (got " << c.max_depth_step_ratio << ")";
  else if (!(c.depth_edge_radius_px >= 1 && c.depth_edge_radius_px <= 8))
    why << "depth_edge_radius_px must be in [1, 8] (got " << c.depth_edge_radius_px << ")";
  else if (std::isnan(c.min_point_z_m) ||
           c.min_point_z_m == std::numeric_limits<double>::infinity())
    why << "min_point_z_m must be a height or -inf (got " << c.min_point_z_m << ")";
  else if (!(c.allocation_stride_px >= 1 && c.allocation_stride_px <= 16))
    why << "allocation_stride_px must be in [1, 16] (got " << c.allocation_stride_px << ")";
  return why.str();
}

DepthImage depthFromDisparity(const float* disparity_px, int width_px, int height_px,
                              int stride_floats, double fx_px, double fy_px, double cx_px,
                              double cy_px, double baseline_m, double min_depth_m,
                              double max_depth_m)
{
  DepthImage depth;
  depth.width_px = width_px;
  depth.height_px = height_px;
  depth.fx_px = fx_px;
  depth.fy_px = fy_px;
  depth.cx_px = cx_px;
  depth.cy_px = cy_px;
  depth.depth_m.assign(static_cast<std::size_t>(width_px) * height_px, 0.0f);
  const float fb = static_cast<float>(fx_px * baseline_m);
  const float z_min = static_cast<float>(min_depth_m), z_max = static_cast<float>(max_depth_m);
  for (int v = 0; v < height_px; ++v)
  {
    const float* row = disparity_px + static_cast<std::ptrdiff_t>(v) * stride_floats;
    float* out = depth.depth_m.data() + static_cast<std::size_t>(v) * width_px;
    for (int u = 0; u < width_px; ++u)
    {
      const float d = row[u];
      // NaN fails the first test, +inf gives z = 0: both are "no depth".
      const float z = d > 0.0f ? fb / d : 0.0f;
      out[u] = z >= z_min && z <= z_max ? z : 0.0f;
    }
  }
  return depth;
}

TsdfMap::TsdfMap(const Config& config) : config_(config)
{
  const std::string why = validate(config);
  if (!why.empty())
    throw std::invalid_argument("TsdfMap: " + why);
  block_side_m_ = config_.voxel_size_m * kBlockSide;
  key_cache_.assign(std::size_t{1} << kKeyCacheBits, KeyCacheEntry{});
}

GridIndex TsdfMap::blockIndexOf(const Eigen::Vector3d& p_M) const
{
  return GridIndex(floorDiv(p_M.x() / block_side_m_), floorDiv(p_M.y() / block_side_m_),
                   floorDiv(p_M.z() / block_side_m_));
}

Eigen::Vector3d TsdfMap::voxelCenter(const GridIndex& b, int x, int y, int z) const
{
  return (b.cast<double>() * kBlockSide + Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5)) *
         config_.voxel_size_m;
}

const TsdfMap::Block* TsdfMap::block(const GridIndex& block_index) const
{
  const auto it = index_.find(packIndex(block_index));
  return it == index_.end() ? nullptr : &blocks_[it->second];
}

std::size_t TsdfMap::allocate(const GridIndex& block_index, std::uint64_t key, bool* allocated)
{
  // Most lookups find the block: find() first (emplace() builds a node before it looks).
  const auto found = index_.find(key);
  *allocated = found == index_.end();
  if (!*allocated)
    return found->second;
  index_.emplace(key, blocks_.size());
  blocks_.emplace_back();
  blocks_.back().index = block_index;
  touched_frame_.push_back(0);
  return blocks_.size() - 1;
}

std::size_t TsdfMap::memoryBytes() const
{
  // A node of the hash table: key, value and the next pointer, rounded up by the allocator.
  const std::size_t node_bytes = 32;
  return blocks_.size() * sizeof(Block) + index_.size() * node_bytes +
         index_.bucket_count() * sizeof(void*) + changed_.capacity() * sizeof(std::size_t) +
         touched_.capacity() * sizeof(std::size_t) +
         touched_frame_.capacity() * sizeof(std::uint32_t);
}

std::size_t TsdfMap::scratchBytes() const
{
  return sizeof(float) * (filtered_.depth_m.capacity() + near_m_.capacity() + far_m_.capacity() +
                          line_.capacity() + prefix_.capacity() + suffix_.capacity()) +
         sizeof(double) * slope_x_.capacity() + sizeof(KeyCacheEntry) * key_cache_.capacity();
}

TsdfMap::IntegrationStats TsdfMap::integrate(const DepthImage& depth,
                                             const Eigen::Isometry3d& T_M_C)
{
  if (depth.width_px <= 0 || depth.height_px <= 0 ||
      depth.depth_m.size() != static_cast<std::size_t>(depth.width_px) * depth.height_px)
  {
    throw std::invalid_argument("TsdfMap::integrate: depth image size " +
                                std::to_string(depth.width_px) + "x" +
                                std::to_string(depth.height_px) + " does not match its " +
                                std::to_string(depth.depth_m.size()) + " values");
  }
  if (!(depth.fx_px > 0.0 && depth.fy_px > 0.0 && std::isfinite(depth.cx_px) &&
        std::isfinite(depth.cy_px)))
  {
    throw std::invalid_argument("TsdfMap::integrate: camera intrinsics must be positive");
  }
  IntegrationStats stats;
  ++frame_;
  touched_.clear();
  filterDepth(depth, &filtered_);
  if (std::isfinite(config_.min_point_z_m))
    dropBelow(T_M_C, config_.min_point_z_m, &filtered_);
  const DepthImage& view = filtered_;

  // Pass 1: the blocks crossed by the truncation band of the sampled pixels. Consecutive
  // samples mostly fall in the block of the previous one: that key is not looked up again.
  const double trunc = config_.truncation_m;
  const double step_m = 0.5 * block_side_m_;
  const float z_min = static_cast<float>(config_.min_depth_m);
  const float z_max = static_cast<float>(config_.max_depth_m);
  const int stride = config_.allocation_stride_px;
  std::uint64_t last_key = ~std::uint64_t{0};
  // In block units: the point at depth z along pixel (u, v)'s ray is t_b + z (x(u) R_b0 +
  // y(v) R_b1 + R_b2), x and y the ray's slopes.
  const double inv_side = 1.0 / block_side_m_;
  const Eigen::Matrix3d R_b = T_M_C.linear() * inv_side;
  const Eigen::Vector3d t_b = T_M_C.translation() * inv_side;
  slope_x_.resize(static_cast<std::size_t>(view.width_px));
  for (int u = 0; u < view.width_px; u += stride)
    slope_x_[static_cast<std::size_t>(u)] = (u - view.cx_px) / view.fx_px;
  for (int v = 0; v < view.height_px; v += stride)
  {
    const float* row = view.depth_m.data() + static_cast<std::size_t>(v) * view.width_px;
    const double y = (v - view.cy_px) / view.fy_px;
    const Eigen::Vector3d row_dir = R_b.col(1) * y + R_b.col(2);
    for (int u = 0; u < view.width_px; u += stride)
    {
      const float d = row[u];
      if (!(d >= z_min && d <= z_max))
        continue;
      const double x = slope_x_[static_cast<std::size_t>(u)];
      const Eigen::Vector3d dir_b = R_b.col(0) * x + row_dir;
      const double z_near = std::max(d - trunc, 0.0), z_far = d + trunc;
      const Eigen::Vector3d near_b = t_b + dir_b * z_near;
      const Eigen::Vector3d span_b = dir_b * (z_far - z_near);
      // The band's length along the ray (m): |(x, y, 1)| (z_far - z_near).
      const double length_m = std::sqrt(1.0 + x * x + y * y) * (z_far - z_near);
      const int samples = 1 + static_cast<int>(std::ceil(length_m / step_m));
      for (int i = 0; i <= samples; ++i)
      {
        const Eigen::Vector3d p_b = near_b + span_b * (double(i) / samples);
        const GridIndex b(floorDiv(p_b.x()), floorDiv(p_b.y()), floorDiv(p_b.z()));
        const std::uint64_t key = packIndex(b);
        if (key == last_key)
          continue;
        last_key = key;
        // The band's blocks come back pixel after pixel: a small direct-mapped cache of the
        // last keys seen spares most hash lookups (blocks never move nor go, so an entry stays
        // right across frames).
        KeyCacheEntry& cached = key_cache_[(key * 0x9E3779B97F4A7C15ull) >> (64 - kKeyCacheBits)];
        std::size_t i_block = cached.index;
        if (cached.key != key)
        {
          bool allocated = false;
          i_block = allocate(b, key, &allocated);
          stats.blocks_allocated += allocated;
          cached = {key, i_block};
        }
        if (touched_frame_[i_block] != frame_)
        {
          touched_frame_[i_block] = frame_;
          touched_.push_back(i_block);
        }
      }
    }
  }
  for (const float d : view.depth_m)
    stats.pixels_with_depth += d > 0.0f;

  // Pass 2: every voxel of those blocks against the pixel it projects to.
  const Eigen::Isometry3d T_C_M = T_M_C.inverse();
  const Eigen::Matrix3f R_C_M = T_C_M.linear().cast<float>();
  const Eigen::Vector3f t_C_M = T_C_M.translation().cast<float>();
  for (const std::size_t i : touched_)
    updateBlock(i, view, R_C_M, t_C_M, &stats);
  stats.blocks_touched = touched_.size();
  return stats;
}

// The point of pixel (u, v) at depth d has the map height d (a(u) + b(v) + r22) + t_z, with
// a(u) = r20 (u - cx) / fx and b(v) = r21 (v - cy) / fy: one multiply-add per pixel.
void TsdfMap::dropBelow(const Eigen::Isometry3d& T_M_C, double min_z_m, DepthImage* depth)
{
  const Eigen::Matrix3d& R = T_M_C.linear();
  const double t_z = T_M_C.translation().z();
  std::vector<float> a(static_cast<std::size_t>(depth->width_px));
  for (int u = 0; u < depth->width_px; ++u)
    a[static_cast<std::size_t>(u)] =
        static_cast<float>(R(2, 0) * (u - depth->cx_px) / depth->fx_px);
  for (int v = 0; v < depth->height_px; ++v)
  {
    const float row_term =
        static_cast<float>(R(2, 1) * (v - depth->cy_px) / depth->fy_px + R(2, 2));
    const float limit = static_cast<float>(min_z_m - t_z);
    float* row = depth->depth_m.data() + static_cast<std::size_t>(v) * depth->width_px;
    for (int u = 0; u < depth->width_px; ++u)
    {
      if (row[u] > 0.0f && row[u] * (a[static_cast<std::size_t>(u)] + row_term) < limit)
        row[u] = 0.0f;
    }
  }
}

void TsdfMap::filterDepth(const DepthImage& depth, DepthImage* filtered)
{
  filtered->width_px = depth.width_px;
  filtered->height_px = depth.height_px;
  filtered->fx_px = depth.fx_px;
  filtered->fy_px = depth.fy_px;
  filtered->cx_px = depth.cx_px;
  filtered->cy_px = depth.cy_px;
  const int w = depth.width_px, h = depth.height_px;
  const std::size_t n = depth.depth_m.size();
  const float z_min = static_cast<float>(config_.min_depth_m);
  const float z_max = static_cast<float>(config_.max_depth_m);
  const float ratio = static_cast<float>(config_.max_depth_step_ratio);
  const int r = config_.depth_edge_radius_px;
  filtered->depth_m.resize(n);
  float* out = filtered->depth_m.data();
  for (std::size_t i = 0; i < n; ++i)
  {
    const float z = depth.depth_m[i];
    out[i] = z >= z_min && z <= z_max ? z : 0.0f;
  }
  if (!(ratio > 0.0f))
    return;
  // Nearest and farthest depth within r of each pixel (square window; a pixel without depth
  // takes no part: holes are the matcher's, not the scene's), rows then columns.
  constexpr float kNoNear = std::numeric_limits<float>::infinity();
  near_m_.resize(n);
  far_m_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    near_m_[i] = out[i] > 0.0f ? out[i] : kNoNear;
    far_m_[i] = out[i];
  }
  const auto nearer = [](float a, float b) { return std::min(a, b); };
  const auto farther = [](float a, float b) { return std::max(a, b); };
  for (int v = 0; v < h; ++v)
  {
    slidingExtremum(near_m_.data() + v * w, w, 1, r, kNoNear, nearer);
    slidingExtremum(far_m_.data() + v * w, w, 1, r, 0.0f, farther);
  }
  slidingExtremumOfColumns(near_m_.data(), w, h, r, kNoNear, nearer);
  slidingExtremumOfColumns(far_m_.data(), w, h, r, 0.0f, farther);
  for (std::size_t i = 0; i < n; ++i)
  {
    const float z = out[i];
    if (z > 0.0f && (far_m_[i] - z > ratio * z || z - near_m_[i] > ratio * z))
      out[i] = 0.0f;
  }
}

template <typename Extremum>
void TsdfMap::slidingExtremumOfColumns(float* image, int w, int h, int r, float neutral,
                                       Extremum extremum)
{
  // The same as slidingExtremum() down every column at once, a whole row at a time (the
  // inner loops run along rows: contiguous and vectorised).
  const int k = 2 * r + 1;
  const int padded = h + 2 * r;
  const std::size_t row = static_cast<std::size_t>(w);
  line_.assign(row, neutral);
  const auto in = [&](int i) { return i >= r && i < r + h ? image + (i - r) * row : line_.data(); };
  prefix_.resize(padded * row);
  suffix_.resize(padded * row);
  for (int start = 0; start < padded; start += k)
  {
    const int end = std::min(start + k, padded);
    std::copy(in(start), in(start) + row, prefix_.begin() + start * row);
    for (int i = start + 1; i < end; ++i)
    {
      const float* src = in(i);
      const float* before = prefix_.data() + (i - 1) * row;
      float* dst = prefix_.data() + i * row;
      for (int u = 0; u < w; ++u)
        dst[u] = extremum(before[u], src[u]);
    }
    std::copy(in(end - 1), in(end - 1) + row, suffix_.begin() + (end - 1) * row);
    for (int i = end - 2; i >= start; --i)
    {
      const float* src = in(i);
      const float* after = suffix_.data() + (i + 1) * row;
      float* dst = suffix_.data() + i * row;
      for (int u = 0; u < w; ++u)
        dst[u] = extremum(after[u], src[u]);
    }
  }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      image[v * row + u] = extremum(suffix_[v * row + u], prefix_[(v + k - 1) * row + u]);
}

template <typename Extremum>
void TsdfMap::slidingExtremum(float* line, int n, int stride, int r, float neutral,
                              Extremum extremum)
{
  // Over the line padded by r neutral values on both sides, by doubling: after the pass with
  // span s, prefix_[i] is the extremum of the s values from i on; the window [i, i + 2r] is
  // then two overlapping spans. Each pass is one contiguous loop (vectorised), log2(2r + 1)
  // passes: for the small radii of the edge filter cheaper than van Herk's two running extrema,
  // whose loops carry a dependency from one value to the next.
  const int k = 2 * r + 1;
  const int padded = n + 2 * r;
  prefix_.assign(padded, neutral);
  for (int i = 0; i < n; ++i)
    prefix_[i + r] = line[i * stride];
  suffix_.resize(padded);
  int span = 1;
  for (; 2 * span <= k; span *= 2)
  {
    const float* from = prefix_.data();
    float* to = suffix_.data();
    for (int i = 0; i + span < padded; ++i)
      to[i] = extremum(from[i], from[i + span]);
    prefix_.swap(suffix_);
  }
  const float* spans = prefix_.data();
  for (int i = 0; i < n; ++i)
    line[i * stride] = extremum(spans[i], spans[i + k - span]);
}

void TsdfMap::updateBlock(std::size_t i_block, const DepthImage& depth,
                          const Eigen::Matrix3f& R_C_M, const Eigen::Vector3f& t_C_M,
                          IntegrationStats* stats)
{
  Block& block = blocks_[i_block];
  const float vs = static_cast<float>(config_.voxel_size_m);
  const Eigen::Vector3f first_M = voxelCenter(block.index, 0, 0, 0).cast<float>();
  const Eigen::Vector3f first_C = R_C_M * first_M + t_C_M;
  const Eigen::Vector3f dx = R_C_M.col(0) * vs, dy = R_C_M.col(1) * vs, dz = R_C_M.col(2) * vs;
  const float fx = static_cast<float>(depth.fx_px), fy = static_cast<float>(depth.fy_px);
  // Nearest pixel: u + 0.5 truncated, valid for u in [-0.5, width - 0.5).
  const float cx = static_cast<float>(depth.cx_px) + 0.5f;
  const float cy = static_cast<float>(depth.cy_px) + 0.5f;
  const float u_end = static_cast<float>(depth.width_px),
              v_end = static_cast<float>(depth.height_px);
  const float z_min = static_cast<float>(config_.min_depth_m);
  const float z_max = static_cast<float>(config_.max_depth_m);
  const float trunc = static_cast<float>(config_.truncation_m);
  const float inv_trunc = 1.0f / trunc;
  const float max_weight = config_.max_weight;
  const float full_weight_sq =
      static_cast<float>(config_.full_weight_depth_m * config_.full_weight_depth_m);
  const float* image = depth.depth_m.data();
  const int width = depth.width_px;
  std::size_t updated = 0;
  Voxel* voxel = block.voxels;
  for (int z = 0; z < kBlockSide; ++z)
  {
    for (int y = 0; y < kBlockSide; ++y)
    {
      Eigen::Vector3f p_C = first_C + dy * static_cast<float>(y) + dz * static_cast<float>(z);
      for (int x = 0; x < kBlockSide; ++x, p_C += dx, ++voxel)
      {
        if (p_C.z() < z_min)
          continue;
        const float inv_z = 1.0f / p_C.z();
        const float u = fx * p_C.x() * inv_z + cx;
        const float v = fy * p_C.y() * inv_z + cy;
        if (!(u >= 0.0f && u < u_end && v >= 0.0f && v < v_end))
          continue;
        const float d = image[static_cast<int>(v) * width + static_cast<int>(u)];
        if (!(d >= z_min && d <= z_max))
          continue;
        const float sdf = d - p_C.z();
        if (sdf < -trunc)
          continue;
        const float tsdf = std::min(sdf * inv_trunc, 1.0f);
        const float w_obs = std::min(1.0f, full_weight_sq * inv_z * inv_z);
        const float w = voxel->weight;
        voxel->tsdf = (voxel->tsdf * w + tsdf * w_obs) / (w + w_obs);
        voxel->weight = std::min(w + w_obs, max_weight);
        ++updated;
      }
    }
  }
  if (updated > 0 && !block.changed)
  {
    block.changed = true;
    changed_.push_back(i_block);
  }
  stats->voxels_updated += updated;
}

std::vector<GridIndex> TsdfMap::takeChangedBlocks()
{
  std::vector<GridIndex> changed;
  changed.reserve(changed_.size());
  for (const std::size_t i : changed_)
  {
    blocks_[i].changed = false;
    changed.push_back(blocks_[i].index);
  }
  changed_.clear();
  return changed;
}

}  // namespace mapping
}  // namespace surface_teleop
