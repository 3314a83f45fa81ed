// Incremental marching cubes (Lorensen and Cline, SIGGRAPH 1987) over the TSDF's blocks: only the
// blocks whose voxels changed since the previous update are meshed again, so a mesh update
// costs what the last frames touched, not what the map holds.
//
// The cubes of a block are those whose lowest corner is one of its voxel centres; their upper
// corners reach into the +x, +y, +z neighbours, so a changed block also re-meshes the seven
// blocks whose cubes reach into it. A cube is meshed when its eight corners were observed with
// at least min_weight; the surface is the tsdf's zero crossing, interpolated linearly along each
// cube edge. The case tables are PCL's (pcl/surface/marching_cubes.h), the classic published
// ones. Not thread-safe.
#pragma once

#include "surface_teleop/mapping/tsdf_map.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace surface_teleop
{
namespace mapping
{
struct BlockMesh
{
  GridIndex index;
  std::vector<Eigen::Vector3f> triangles_m;  // map frame, three vertices per triangle
};

// Appends the triangles of one block of `map` to `triangles_m` (nothing for an unallocated one).
void meshBlock(const TsdfMap& map, const GridIndex& block_index, float min_weight,
               std::vector<Eigen::Vector3f>* triangles_m);

class BlockMesher
{
public:
  struct Config
  {
    // Observations a voxel needs before the surface goes through it: one stereo frame's
    // outliers alone make no triangles.
    float min_weight = 2.0f;
  };

  // Throws std::invalid_argument when validate(config) fails.
  explicit BlockMesher(const Config& config);

  // Takes the map's changed blocks and meshes them again with their neighbours. Returns the
  // blocks whose mesh changed, including those whose mesh became empty (removed from meshes()).
  std::vector<GridIndex> update(TsdfMap* map);

  // Every block with at least one triangle, by packIndex().
  const std::unordered_map<std::uint64_t, BlockMesh>& meshes() const
  {
    return meshes_;
  }
  // nullptr when the block has no triangle.
  const BlockMesh* mesh(const GridIndex& block_index) const;
  std::size_t triangleCount() const;

private:
  Config config_;
  std::unordered_map<std::uint64_t, BlockMesh> meshes_;
  std::vector<Eigen::Vector3f> scratch_;
};

std::string validate(const BlockMesher::Config& config);

}  // namespace mapping
}  // namespace surface_teleop
