// Files written from the map: the mesh as a binary PLY (for MeshLab, CloudCompare, Open3D) and
// the occupied and free space as an OctoMap .bt (liboctomap's binary format: each leaf at the
// TSDF's voxel size is occupied or free, for planners and octovis).
#pragma once

#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/tsdf_map.h"

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace mapping
{
struct ExportStats
{
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t occupied_voxels = 0;
  std::size_t free_voxels = 0;
};

// Writes every block's triangles (binary little-endian PLY, float x y z per vertex, one
// triangle per face, vertices not shared). Returns false with *why set when the file cannot be
// written.
bool writePly(const BlockMesher& mesher, const std::string& path, ExportStats* stats,
              std::string* why);

// Reads back the vertices of a PLY written by writePly (binary little-endian, the vertex
// element first with float x y z only). Returns false with *why set when the file cannot be read
// or is not in that format.
bool readPlyVertices(const std::string& path, std::vector<Eigen::Vector3f>* vertices,
                     std::string* why);

// Writes the map as an OctoMap at the map's voxel size: a voxel observed with at least
// min_weight is occupied when the surface passes through it (|distance| below half its
// diagonal), free when it is a full truncation distance in front of the surface. Returns false
// with *why set when the file cannot be written.
bool writeOctomap(const TsdfMap& map, float min_weight, const std::string& path, ExportStats* stats,
                  std::string* why);

}  // namespace mapping
}  // namespace surface_teleop
