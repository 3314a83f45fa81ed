#include "surface_teleop/mapping/map_export.h"

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace surface_teleop
{
namespace mapping
{
bool writePly(const BlockMesher& mesher, const std::string& path, ExportStats* stats,
              std::string* why)
{
  std::size_t vertices = 0;
  for (const auto& entry : mesher.meshes())
    vertices += entry.second.triangles_m.size();
  std::ofstream out(path, std::ios::binary);
  if (!out)
  {
    *why = "cannot open " + path + " for writing";
    return false;
  }
  const std::size_t triangles = vertices / 3;
  out << "ply\nformat binary_little_endian 1.0\ncomment surface_teleop tsdf_mapper, map frame, m\n"
      << "element vertex " << vertices << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << triangles << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& entry : mesher.meshes())
    for (const Eigen::Vector3f& p : entry.second.triangles_m)
      out.write(reinterpret_cast<const char*>(p.data()), 3 * sizeof(float));
  // x86 is little-endian, as the header says.
  char face[1 + 3 * sizeof(std::int32_t)];
  face[0] = 3;
  for (std::size_t t = 0; t < triangles; ++t)
  {
    const std::int32_t ids[3] = {static_cast<std::int32_t>(3 * t),
                                 static_cast<std::int32_t>(3 * t + 1),
                                 static_cast<std::int32_t>(3 * t + 2)};
    std::memcpy(face + 1, ids, sizeof(ids));
    out.write(face, sizeof(face));
  }
  out.close();
  if (!out)
  {
    *why = "writing " + path + " failed";
    return false;
  }
  stats->vertices = vertices;
  stats->triangles = triangles;
  return true;
}

bool readPlyVertices(const std::string& path, std::vector<Eigen::Vector3f>* vertices,
                     std::string* why)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    *why = "cannot open " + path;
    return false;
  }
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line) && line != "end_header")
    header.push_back(line);
  // The layout writePly writes; anything else would be misread as floats.
  std::size_t count = 0;
  bool counted = false;
  std::vector<std::string> vertex_properties;
  bool in_vertex = false;
  for (const std::string& h : header)
  {
    std::istringstream words(h);
    std::string keyword, a, b;
    words >> keyword >> a >> b;
    if (keyword == "element")
    {
      in_vertex = a == "vertex" && !counted;
      if (in_vertex)
      {
        count = std::stoul(b);
        counted = true;
      }
    }
    else if (keyword == "property" && in_vertex)
      vertex_properties.push_back(a + " " + b);
  }
  const bool binary_le =
      header.size() > 1 && header[0] == "ply" && header[1] == "format binary_little_endian 1.0";
  if (line != "end_header" || !binary_le || !counted ||
      vertex_properties != std::vector<std::string>{"float x", "float y", "float z"})
  {
    *why = path + " is not a binary little-endian PLY of float x y z vertices";
    return false;
  }
  vertices->resize(count);
  in.read(reinterpret_cast<char*>(vertices->data()),
          static_cast<std::streamsize>(count * 3 * sizeof(float)));
  if (static_cast<std::size_t>(in.gcount()) != count * 3 * sizeof(float))
  {
    *why = path + " ends before its " + std::to_string(count) + " vertices";
    vertices->clear();
    return false;
  }
  return true;
}

bool writeOctomap(const TsdfMap& map, float min_weight, const std::string& path, ExportStats* stats,
                  std::string* why)
{
  const double voxel = map.config().voxel_size_m;
  // tsdf is distance / truncation: the surface's voxels are within half a diagonal of it.
  const float occupied_below =
      static_cast<float>(0.5 * std::sqrt(3.0) * voxel / map.config().truncation_m);
  octomap::OcTree tree(voxel);
  std::size_t occupied = 0, free = 0;
  for (const TsdfMap::Block& block : map.blocks())
  {
    for (int z = 0; z < TsdfMap::kBlockSide; ++z)
      for (int y = 0; y < TsdfMap::kBlockSide; ++y)
        for (int x = 0; x < TsdfMap::kBlockSide; ++x)
        {
          const TsdfMap::Voxel& v =
              block.voxels[(z * TsdfMap::kBlockSide + y) * TsdfMap::kBlockSide + x];
          if (v.weight < min_weight)
            continue;
          const bool is_occupied = std::abs(v.tsdf) < occupied_below;
          if (!is_occupied && v.tsdf < 1.0f)
            continue;
          const Eigen::Vector3d c = map.voxelCenter(block.index, x, y, z);
          tree.updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                           static_cast<float>(c.z())),
                          is_occupied, true);
          ++(is_occupied ? occupied : free);
        }
  }
  tree.updateInnerOccupancy();
  if (!tree.writeBinary(path))
  {
    *why = "OctoMap could not write " + path;
    return false;
  }
  stats->occupied_voxels = occupied;
  stats->free_voxels = free;
  return true;
}

}  // namespace mapping
}  // namespace surface_teleop
