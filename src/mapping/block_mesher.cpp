#include "surface_teleop/mapping/block_mesher.h"

#include <pcl/surface/marching_cubes.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace surface_teleop
{
namespace mapping
{
namespace
{
constexpr int kSide = TsdfMap::kBlockSide;
constexpr int kGrid = kSide + 1;  // a block's voxels and the first layer of its neighbours

// Corner offsets in the order of PCL's tables (its corner i: x set for i = 1, 2, 5, 6; z set for
// i = 2, 3, 6, 7; y set for i >= 4) and the two corners of each of the 12 edges.
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1},
                               {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                              {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

int gridAt(int x, int y, int z)
{
  return (z * kGrid + y) * kGrid + x;
}
}  // namespace

std::string validate(const BlockMesher::Config& config)
{
  std::ostringstream why;
  if (!(config.min_weight > 0.0f && config.min_weight < 1e6f))
    why << "min_weight must be in (0, 1e6) (got " << config.min_weight << ")";
  return why.str();
}

void meshBlock(const TsdfMap& map, const GridIndex& block_index, float min_weight,
               std::vector<Eigen::Vector3f>* triangles_m)
{
  const TsdfMap::Block* block = map.block(block_index);
  if (!block)
    return;
  // The 9^3 tsdf values of the block and its upper neighbours' first layer; NaN where a voxel is
  // unobserved or its block unallocated.
  constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  float grid[kGrid * kGrid * kGrid];
  const TsdfMap::Block* neighbours[2][2][2];
  for (int i = 0; i < 8; ++i)
  {
    const int ox = i & 1, oy = (i >> 1) & 1, oz = (i >> 2) & 1;
    neighbours[oz][oy][ox] = i == 0 ? block : map.block(block_index + GridIndex(ox, oy, oz));
  }
  for (int z = 0; z < kGrid; ++z)
    for (int y = 0; y < kGrid; ++y)
      for (int x = 0; x < kGrid; ++x)
      {
        const TsdfMap::Block* b = neighbours[z / kSide][y / kSide][x / kSide];
        float value = kNone;
        if (b)
        {
          const TsdfMap::Voxel& v =
              b->voxels[((z % kSide) * kSide + (y % kSide)) * kSide + (x % kSide)];
          value = v.weight >= min_weight ? v.tsdf : kNone;
        }
        grid[gridAt(x, y, z)] = value;
      }

  const float vs = static_cast<float>(map.config().voxel_size_m);
  const Eigen::Vector3f origin = map.voxelCenter(block_index, 0, 0, 0).cast<float>();
  for (int z = 0; z < kSide; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x)
      {
        float value[8];
        int cube = 0;
        bool observed = true;
        for (int c = 0; c < 8; ++c)
        {
          value[c] = grid[gridAt(x + kCorner[c][0], y + kCorner[c][1], z + kCorner[c][2])];
          observed = observed && !std::isnan(value[c]);
          cube |= (value[c] < 0.0f) << c;  // bit set: behind the surface
        }
        if (!observed || pcl::edgeTable[cube] == 0)
          continue;
        Eigen::Vector3f on_edge[12];
        for (int e = 0; e < 12; ++e)
        {
          if (!(pcl::edgeTable[cube] & (1u << e)))
            continue;
          const int a = kEdge[e][0], b = kEdge[e][1];
          const float t = value[a] / (value[a] - value[b]);
          const Eigen::Vector3f pa(x + kCorner[a][0], y + kCorner[a][1], z + kCorner[a][2]);
          const Eigen::Vector3f pb(x + kCorner[b][0], y + kCorner[b][1], z + kCorner[b][2]);
          on_edge[e] = origin + (pa + t * (pb - pa)) * vs;
        }
        for (int i = 0; pcl::triTable[cube][i] != -1; ++i)
          triangles_m->push_back(on_edge[pcl::triTable[cube][i]]);
      }
}

BlockMesher::BlockMesher(const Config& config) : config_(config)
{
  const std::string why = validate(config);
  if (!why.empty())
    throw std::invalid_argument("BlockMesher: " + why);
}

std::vector<GridIndex> BlockMesher::update(TsdfMap* map)
{
  // A changed block's values are corners of its own cubes and of those of the seven blocks
  // below it (in x, y, z).
  std::unordered_set<std::uint64_t> queued;
  std::vector<GridIndex> to_mesh;
  for (const GridIndex& b : map->takeChangedBlocks())
    for (int i = 0; i < 8; ++i)
    {
      const GridIndex n = b - GridIndex(i & 1, (i >> 1) & 1, (i >> 2) & 1);
      if (queued.insert(packIndex(n)).second)
        to_mesh.push_back(n);
    }
  std::vector<GridIndex> changed;
  for (const GridIndex& b : to_mesh)
  {
    scratch_.clear();
    meshBlock(*map, b, config_.min_weight, &scratch_);
    const std::uint64_t key = packIndex(b);
    const auto it = meshes_.find(key);
    if (scratch_.empty())
    {
      if (it != meshes_.end())
      {
        meshes_.erase(it);
        changed.push_back(b);
      }
      continue;
    }
    // A neighbour re-meshed for its corners often comes out the same: nothing to send again.
    if (it != meshes_.end() && it->second.triangles_m == scratch_)
      continue;
    BlockMesh& mesh = it != meshes_.end() ? it->second : meshes_[key];
    mesh.index = b;
    mesh.triangles_m.swap(scratch_);
    changed.push_back(b);
  }
  return changed;
}

const BlockMesh* BlockMesher::mesh(const GridIndex& block_index) const
{
  const auto it = meshes_.find(packIndex(block_index));
  return it == meshes_.end() ? nullptr : &it->second;
}

std::size_t BlockMesher::triangleCount() const
{
  std::size_t n = 0;
  for (const auto& entry : meshes_)
    n += entry.second.triangles_m.size() / 3;
  return n;
}

}  // namespace mapping
}  // namespace surface_teleop
