// Voxel-hashed truncated signed distance field (Niessner et al., "Real-time 3D reconstruction at
// scale using voxel hashing", SIGGRAPH Asia 2013): blocks of 8^3 voxels kept in a hash map and
// allocated only where depth lands, each voxel a running weighted mean of the truncated
// projective distance to the surface (Curless and Levoy 1996).
//
// Integration of one depth frame, in two passes:
//   0. pixels with a depth within depth_edge_radius_px that differs from theirs by more than
//      max_depth_step_ratio are dropped (at depth edges);
//   1. allocation: every allocation_stride_px-th pixel's ray segment [d - truncation,
//      d + truncation] marks the blocks it crosses;
//   2. projective update: each voxel of a marked block is projected into the image; where the
//      pixel has a depth d and the voxel lies at z along the optical axis,
//      sdf = d - z (positive in front of the surface); a voxel with sdf >= -truncation takes
//      tsdf = min(sdf, truncation) / truncation into its mean with weight
//      min(1, (full_weight_depth_m / d)^2) (up to max_weight).
// The blocks whose voxels changed are remembered until takeChangedBlocks() (the mesher's input).
//
// Frames: the map frame M (REP-105 `map`), the camera frame C (optical: z forward, x right,
// y down). Not thread-safe: one thread integrates, meshes and exports.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace surface_teleop
{
namespace mapping
{
// A depth image along the optical axis of a rectified pinhole camera; a value that is not a
// finite positive number means "no depth" for that pixel.
struct DepthImage
{
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0, fy_px = 0.0, cx_px = 0.0, cy_px = 0.0;
  std::vector<float> depth_m;  // row-major, width_px * height_px
};

// Depth from a left disparity image (pixels; <= 0 or not finite: none) of a rectified pair:
// z = fx * baseline / d, kept only in [min_depth_m, max_depth_m]. `stride_floats` is the row
// pitch of `disparity_px` in floats.
DepthImage depthFromDisparity(const float* disparity_px, int width_px, int height_px,
                              int stride_floats, double fx_px, double fy_px, double cx_px,
                              double cy_px, double baseline_m, double min_depth_m,
                              double max_depth_m);

// Integer index of a block (or of a voxel, in voxel units) in the map frame.
using GridIndex = Eigen::Vector3i;

class TsdfMap
{
public:
  static constexpr int kBlockSide = 8;
  static constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

  struct Config
  {
    double voxel_size_m = 0.05;
    // Three voxels: the stereo depth's noise at the inspection distance (4 m: about 2 cm for
    // 0.1 px of disparity) stays well inside the band.
    double truncation_m = 0.15;
    // Depths outside this range are not integrated (the stereo depth error grows with z^2).
    double min_depth_m = 0.3;
    double max_depth_m = 6.0;
    // An observation nearer than this counts 1, a farther one (full_weight_depth_m / z)^2: the
    // stereo depth's error grows with z^2, so a far view of a surface also seen from near
    // counts less, and one seen only from far needs more views to reach the mesher's
    // min_weight.
    double full_weight_depth_m = 4.0;
    // Cap of a voxel's weight: the mean keeps following a changing scene.
    float max_weight = 64.0f;
    // A pixel with a depth within depth_edge_radius_px (square window) that differs from its
    // own by more than max_depth_step_ratio of it is not integrated (ratio 0: all are): stereo
    // depth is least reliable at depth edges, where the foreground's outline fattens over the
    // background and the matcher's smoothing leaves a ramp of mixed depths a few pixels wide.
    double max_depth_step_ratio = 0.05;
    int depth_edge_radius_px = 4;
    // A pixel whose point lies below this height of the map frame is not integrated (nor its
    // ray, which would carve the floor it crossed): nothing is seen below the take-off floor
    // (z = 0 of map), but a camera near it sees the floor closer than the matcher's disparity
    // range, and those false matches land metres below. -inf: off.
    double min_point_z_m = -std::numeric_limits<double>::infinity();
    // Allocation looks at every n-th pixel in both directions: a 40 cm block seen from 6 m
    // still spans 18 pixels, so n = 2 misses nothing but slivers.
    int allocation_stride_px = 2;
  };

  struct Voxel
  {
    float tsdf = 1.0f;    // truncated signed distance / truncation_m, in [-1, 1]
    float weight = 0.0f;  // 0: never observed
  };

  struct Block
  {
    GridIndex index;
    Voxel voxels[kBlockVoxels];  // x fastest, then y, then z
    bool changed = false;        // since the last takeChangedBlocks()
  };

  struct IntegrationStats
  {
    std::size_t pixels_with_depth = 0;  // in range and not at a depth edge
    std::size_t blocks_touched = 0;     // blocks in the truncation band of this frame
    std::size_t blocks_allocated = 0;   // new this frame
    std::size_t voxels_updated = 0;
  };

  // Throws std::invalid_argument when validate(config) fails.
  explicit TsdfMap(const Config& config);

  const Config& config() const
  {
    return config_;
  }

  // Integrates one depth frame seen from T_M_C (the camera in the map frame). Throws
  // std::invalid_argument when the image's size and data disagree or its intrinsics are not
  // positive.
  IntegrationStats integrate(const DepthImage& depth, const Eigen::Isometry3d& T_M_C);

  // Blocks whose voxels changed since the previous call, each once.
  std::vector<GridIndex> takeChangedBlocks();

  // nullptr when the block is not allocated.
  const Block* block(const GridIndex& block_index) const;
  // Every allocated block, in allocation order.
  const std::deque<Block>& blocks() const
  {
    return blocks_;
  }

  double blockSideM() const
  {
    return block_side_m_;
  }
  // The block holding point p_M.
  GridIndex blockIndexOf(const Eigen::Vector3d& p_M) const;
  // Centre of voxel (x, y, z) of a block, in the map frame.
  Eigen::Vector3d voxelCenter(const GridIndex& block_index, int x, int y, int z) const;

  std::size_t blockCount() const
  {
    return blocks_.size();
  }
  // Bytes held by the map: the blocks and the hash table's nodes and buckets.
  std::size_t memoryBytes() const;
  // Bytes of the per-frame buffers (the filtered depth, the edge filter's, the allocation's
  // key cache and column slopes), which do not grow with the map.
  std::size_t scratchBytes() const;

private:
  // The depth integrate() uses: out-of-range pixels and those near depth edges set to 0.
  void filterDepth(const DepthImage& depth, DepthImage* filtered);
  // Zeroes the pixels whose point lies below min_z_m in map (Config::min_point_z_m).
  static void dropBelow(const Eigen::Isometry3d& T_M_C, double min_z_m, DepthImage* depth);
  // Replaces each of the n values of `line` (`stride` apart) by the extremum of those within r.
  template <typename Extremum>
  void slidingExtremum(float* line, int n, int stride, int r, float neutral, Extremum extremum);
  // The same down each column of a w x h row-major image.
  template <typename Extremum>
  void slidingExtremumOfColumns(float* image, int w, int h, int r, float neutral,
                                Extremum extremum);
  // Index in blocks_ of the block, allocated when new.
  std::size_t allocate(const GridIndex& block_index, std::uint64_t key, bool* allocated);
  void updateBlock(std::size_t i_block, const DepthImage& depth, const Eigen::Matrix3f& R_C_M,
                   const Eigen::Vector3f& t_C_M, IntegrationStats* stats);

  Config config_;
  double block_side_m_;
  std::unordered_map<std::uint64_t, std::size_t> index_;  // packed GridIndex -> blocks_
  std::deque<Block> blocks_;  // a deque: blocks never move once allocated
  std::vector<std::size_t> changed_;
  std::vector<std::size_t> touched_;  // scratch of integrate()
  // Per block (as blocks_): the last integrate() whose band crossed it. Apart from the blocks'
  // 4 kB of voxels, so that the allocation pass's checks stay in cache.
  std::vector<std::uint32_t> touched_frame_;
  std::vector<double> slope_x_;  // scratch of integrate(): (u - cx) / fx of each column
  DepthImage filtered_;          // scratch of integrate(): depth without its edges
  // Scratch of filterDepth(): nearest and farthest depth around each pixel, one padded line.
  std::vector<float> near_m_, far_m_, line_, prefix_, suffix_;
  std::uint32_t frame_ = 0;
  // Scratch of integrate()'s allocation pass: packed key -> index in blocks_, direct-mapped.
  // No packed key has its top bit set (packIndex: 63 bits), so ~0 marks an empty entry.
  static constexpr int kKeyCacheBits = 12;
  struct KeyCacheEntry
  {
    std::uint64_t key = ~std::uint64_t{0};
    std::size_t index = 0;
  };
  std::vector<KeyCacheEntry> key_cache_;
};

// Packs a block index (each coordinate within +-2^20 blocks: +-420 km at 5 cm) into a hash key.
std::uint64_t packIndex(const GridIndex& index);

// Empty when valid, else the first bad field and why ("voxel_size_m must be > 0 (got 0)").
std::string validate(const TsdfMap::Config& config);

}  // namespace mapping
}  // namespace surface_teleop
