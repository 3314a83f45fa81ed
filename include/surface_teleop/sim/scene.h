// The simulated world seen by the stereo camera: planar, textured faces (boxes, rectangles,
// faceted vertical cylinders) in the map frame, with procedural textures and a fixed light.
// Loaded from YAML (config/scenes/, format in doc/scenes.md)
// or built in code. A Scene is immutable once built and can be shared by renderers on several
// threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace sim
{
// Thrown by the scene loader; what() names the file and the entry ("objects[3] (pillar):
// size must have 3 positive numbers").
class SceneError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

enum class TextureType
{
  kConcrete,      // fine grain, pits and stains: rich texture
  kFloor,         // polished concrete slab with expansion joints: weak texture
  kBrick,         // courses of bricks with mortar joints
  kPaintedMetal,  // almost uniform paint, panel seams and a few scratches: low texture
  kCorrugated,    // cladding: periodic ribs (a stereo matcher's repetitive pattern)
  kWood,          // planks with grain (crates, pallets, shelves)
  kHazard,        // diagonal warning stripes (pillar foot, mezzanine edge)
  kFlat,          // plain paint with sensor-scale grain only: a textureless area
};

// Returns false when `name` is not one of the YAML names (concrete, floor, brick,
// painted_metal, corrugated, wood, hazard, flat).
bool textureTypeFromString(const std::string& name, TextureType* type);
const char* toString(TextureType type);

struct TextureSpec
{
  TextureType type = TextureType::kConcrete;
  // Mean albedo in (0, 1]; the rendered gray level is about 255 * albedo * light * gain.
  double mean_albedo = 0.5;
  // RMS contrast of the albedo (standard deviation / mean), reached after clipping to [0, 1]
  // when the mean leaves room for it.
  double contrast = 0.25;
  // Side of the square, seamlessly repeating tile the pattern is drawn on, in metres.
  double tile_m = 2.0;
  std::uint32_t seed = 1;
};

// A tileable texture tile and its mipmaps (box-filtered halvings), sampled in metres of
// surface coordinates. Immutable after construction.
class Texture
{
public:
  static constexpr int kTileSizePx = 512;

  // Throws std::invalid_argument when the spec is out of range.
  explicit Texture(const TextureSpec& spec);

  const TextureSpec& spec() const
  {
    return spec_;
  }
  int levels() const
  {
    return static_cast<int>(levels_.size());
  }
  double texelsPerMetre() const
  {
    return texels_per_m_;
  }
  // Bilinear sample of mip level `level` (clamped to the chain) at surface coordinates
  // (s_m, t_m); albedo in [0, 1].
  float sample(float s_m, float t_m, int level) const;
  // Texels of level 0, row-major, kTileSizePx x kTileSizePx (albedo * 255).
  const std::vector<std::uint8_t>& baseLevel() const
  {
    return levels_.front();
  }

private:
  TextureSpec spec_;
  double texels_per_m_;
  std::vector<std::vector<std::uint8_t>> levels_;
  std::vector<float> level_scale_;  // texels per metre of each level
};

inline float Texture::sample(float s_m, float t_m, int level) const
{
  level = std::clamp(level, 0, static_cast<int>(levels_.size()) - 1);
  const int size = kTileSizePx >> level;
  const int mask = size - 1;
  const float x = s_m * level_scale_[level] - 0.5f;
  const float y = t_m * level_scale_[level] - 0.5f;
  // floor() without the libm call: truncate, then step down for negative non-integers.
  int xi = static_cast<int>(x), yi = static_cast<int>(y);
  xi -= x < static_cast<float>(xi);
  yi -= y < static_cast<float>(yi);
  const float ax = x - static_cast<float>(xi), ay = y - static_cast<float>(yi);
  const int x0 = xi & mask, y0 = yi & mask;
  const int x1 = (x0 + 1) & mask, y1 = (y0 + 1) & mask;
  const std::uint8_t* row0 = levels_[level].data() + y0 * size;
  const std::uint8_t* row1 = levels_[level].data() + y1 * size;
  const float top = row0[x0] + ax * (row0[x1] - row0[x0]);
  const float bottom = row1[x0] + ax * (row1[x1] - row1[x0]);
  return (top + ay * (bottom - top)) * (1.0f / 255.0f);
}

// One planar convex polygon of the scene. The texture coordinates of a point X of the face are
// ((X - texture_origin_m) . texture_u, (X - texture_origin_m) . texture_v) in metres.
struct Face
{
  std::vector<Eigen::Vector3d> corners_m;  // convex, counter-clockwise seen from the normal
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward, unit
  Eigen::Vector3d texture_origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d texture_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d texture_v = Eigen::Vector3d::UnitY();
  int texture = 0;            // index into Scene::textures()
  bool double_sided = false;  // rectangles are seen from both sides, solids from outside
  int object = 0;             // index into Scene::objectNames()
};

struct BoxSpec
{
  std::string name;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // box axes in the scene frame
  TextureSpec texture;
};

// A double-sided rectangle spanned by two orthogonal unit axes.
struct RectangleSpec
{
  std::string name;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  double size_u_m = 1.0;
  double size_v_m = 1.0;
  TextureSpec texture;
};

// A vertical cylinder (barrel, tank, round column) as a prism of `segments` flat facets
// (the renderer draws planar faces only) with its two caps.
struct CylinderSpec
{
  std::string name;
  Eigen::Vector3d base_center_m = Eigen::Vector3d::Zero();
  double radius_m = 0.5;
  double height_m = 1.0;
  int segments = 24;
  TextureSpec texture;
};

// Uniform ambient light plus one directional light (skylights): a face of normal n receives
// ambient + directional * max(0, n . direction_to_light). No shadows.
struct Lighting
{
  double ambient = 0.6;
  double directional = 0.4;
  Eigen::Vector3d direction_to_light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
};

// Distance from p to a face (a convex planar polygon).
double distanceToFace(const Face& face, const Eigen::Vector3d& p);

class Scene
{
public:
  // Each add* throws std::invalid_argument (naming the object) on a degenerate primitive.
  void addBox(const BoxSpec& box);
  void addRectangle(const RectangleSpec& rectangle);
  void addCylinder(const CylinderSpec& cylinder);
  void setLighting(const Lighting& lighting);
  // Moves every face by T_new_old (used to express a warehouse-frame scene in the map frame).
  void transform(const Eigen::Isometry3d& T_new_old);

  const std::vector<Face>& faces() const
  {
    return faces_;
  }
  const std::vector<std::shared_ptr<const Texture>>& textures() const
  {
    return textures_;
  }
  const std::vector<std::string>& objectNames() const
  {
    return object_names_;
  }
  const Lighting& lighting() const
  {
    return lighting_;
  }
  // Light a face of outward unit normal n receives.
  double shade(const Eigen::Vector3d& normal) const;
  // Distance from p_m to the nearest face whose object's name starts with `object_prefix`
  // (every face when empty); +inf when no face matches. Brute force over the faces.
  double distance(const Eigen::Vector3d& p_m, const std::string& object_prefix = "") const;
  // Signed distance from p_m to the nearest face that reaches above `min_height_m` (faces
  // wholly below it, the floor and the markings painted on it, are skipped): negative when p_m
  // is behind that face of a solid (inside a box or a cylinder; rectangles have no inside).
  // The flight's clearance to the structures. `object`, when given, receives the nearest
  // object's name. +inf when no face is left. Brute force over the faces.
  double clearance(const Eigen::Vector3d& p_m, double min_height_m,
                   std::string* object = nullptr) const;

private:
  int textureIndex(const TextureSpec& spec);
  int addObject(const std::string& name);
  void addFace(std::vector<Eigen::Vector3d> corners, const Eigen::Vector3d& u_axis, int texture,
               bool double_sided, int object);

  std::vector<Face> faces_;
  std::vector<std::shared_ptr<const Texture>> textures_;
  std::vector<std::string> object_names_;
  Lighting lighting_;
};

// Parses a scene file's text. `origin` names an entry of the file's `origins` map: the pose
// of the map frame in the scene's frame, so that one warehouse serves several missions whose
// surfaces are all defined around the map origin; empty means the scene frame is the map
// frame. `source` is the file name used in error messages. Throws SceneError naming the entry.
Scene parseScene(const std::string& yaml_text, const std::string& origin,
                 const std::string& source = "scene");
// Reads and parses a scene file; throws SceneError.
Scene loadScene(const std::string& path, const std::string& origin);

}  // namespace sim
}  // namespace surface_teleop
