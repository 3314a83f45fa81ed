#include "surface_teleop/sim/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

namespace surface_teleop
{
namespace sim
{
namespace
{
constexpr int kN = Texture::kTileSizePx;
constexpr double kPi = 3.14159265358979323846;

struct TextureName
{
  TextureType type;
  const char* name;
};
constexpr TextureName kTextureNames[] = {
    {TextureType::kConcrete, "concrete"},     {TextureType::kFloor, "floor"},
    {TextureType::kBrick, "brick"},           {TextureType::kPaintedMetal, "painted_metal"},
    {TextureType::kCorrugated, "corrugated"}, {TextureType::kWood, "wood"},
    {TextureType::kHazard, "hazard"},         {TextureType::kFlat, "flat"}};

using Tile = std::vector<float>;

// Tileable value noise: a random lattice of cells x cells values, smoothly interpolated, so
// that the tile repeats without seams (cells divides kN).
Tile valueNoise(int cells, std::mt19937* rng)
{
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::vector<float> lattice(static_cast<size_t>(cells) * cells);
  for (float& v : lattice)
    v = uniform(*rng);
  Tile tile(static_cast<size_t>(kN) * kN);
  const float scale = static_cast<float>(cells) / kN;
  for (int y = 0; y < kN; ++y)
  {
    const float fy = y * scale;
    const int y0 = static_cast<int>(fy);
    const float ty = fy - y0;
    const float wy = ty * ty * (3.0f - 2.0f * ty);
    const int y1 = (y0 + 1) % cells;
    for (int x = 0; x < kN; ++x)
    {
      const float fx = x * scale;
      const int x0 = static_cast<int>(fx);
      const float tx = fx - x0;
      const float wx = tx * tx * (3.0f - 2.0f * tx);
      const int x1 = (x0 + 1) % cells;
      const float top = lattice[y0 * cells + x0] * (1 - wx) + lattice[y0 * cells + x1] * wx;
      const float bottom = lattice[y1 * cells + x0] * (1 - wx) + lattice[y1 * cells + x1] * wx;
      tile[static_cast<size_t>(y) * kN + x] = top * (1 - wy) + bottom * wy;
    }
  }
  return tile;
}

// Fractal sum of octaves from base_cells up to one cell per texel.
Tile fractalNoise(int base_cells, double persistence, std::mt19937* rng)
{
  Tile sum(static_cast<size_t>(kN) * kN, 0.0f);
  float amplitude = 1.0f;
  for (int cells = base_cells; cells <= kN; cells *= 2)
  {
    const Tile octave = valueNoise(cells, rng);
    for (size_t i = 0; i < sum.size(); ++i)
      sum[i] += amplitude * octave[i];
    amplitude *= static_cast<float>(persistence);
  }
  return sum;
}

void addScaled(const Tile& source, float weight, Tile* target)
{
  for (size_t i = 0; i < target->size(); ++i)
    (*target)[i] += weight * source[i];
}

float& at(Tile* tile, int x, int y)
{
  return (*tile)[static_cast<size_t>((y + kN) % kN) * kN + (x + kN) % kN];
}

// Small discs of `value` (pits in concrete, rivets, dirt).
void addSpots(int count, float min_radius_px, float max_radius_px, float value, std::mt19937* rng,
              Tile* tile)
{
  std::uniform_real_distribution<float> position(0.0f, static_cast<float>(kN));
  std::uniform_real_distribution<float> radius(min_radius_px, max_radius_px);
  for (int k = 0; k < count; ++k)
  {
    const float cx = position(*rng), cy = position(*rng), r = radius(*rng);
    const int ri = static_cast<int>(std::ceil(r));
    for (int dy = -ri; dy <= ri; ++dy)
      for (int dx = -ri; dx <= ri; ++dx)
        if (dx * dx + dy * dy <= r * r)
          at(tile, static_cast<int>(cx) + dx, static_cast<int>(cy) + dy) += value;
  }
}

// Thin straight segments of `value` (scratches).
void addScratches(int count, float value, std::mt19937* rng, Tile* tile)
{
  std::uniform_real_distribution<float> position(0.0f, static_cast<float>(kN));
  std::uniform_real_distribution<float> angle(0.0f, static_cast<float>(kPi));
  std::uniform_real_distribution<float> length(20.0f, 120.0f);
  for (int k = 0; k < count; ++k)
  {
    const float x0 = position(*rng), y0 = position(*rng), a = angle(*rng), l = length(*rng);
    for (float s = 0.0f; s < l; s += 0.5f)
      at(tile, static_cast<int>(x0 + s * std::cos(a)), static_cast<int>(y0 + s * std::sin(a))) =
          value;
  }
}

// The pattern of each type, before normalisation: only its shape matters, the spec's mean and
// contrast are applied afterwards. Rows of the tile run along the texture's v axis (up on
// walls), so brick courses and planks are horizontal.
Tile pattern(TextureType type, std::mt19937* rng)
{
  Tile p;
  switch (type)
  {
    case TextureType::kConcrete:
    {
      p = fractalNoise(4, 0.65, rng);
      addScaled(valueNoise(4, rng), 0.35f, &p);
      addSpots(400, 0.7f, 2.5f, -2.0f, rng, &p);
      break;
    }
    case TextureType::kFloor:
    {
      p = fractalNoise(16, 0.5, rng);
      addScaled(valueNoise(4, rng), 0.6f, &p);  // stains and wear
      addSpots(60, 1.0f, 4.0f, -1.5f, rng, &p);
      for (int i = 0; i < kN; ++i)
        for (int w = 0; w < 2; ++w)  // expansion joints at the tile's edges
          at(&p, i, w) = at(&p, w, i) = -4.0f;
      break;
    }
    case TextureType::kBrick:
    {
      constexpr int kCourses = 8, kBricksPerCourse = 3, kMortarPx = 5;
      const Tile grain = fractalNoise(32, 0.55, rng);
      std::uniform_real_distribution<float> brick_shade(-1.0f, 1.0f);
      std::vector<float> shades(kCourses * kBricksPerCourse);
      for (float& s : shades)
        s = brick_shade(*rng);
      p.assign(static_cast<size_t>(kN) * kN, 0.0f);
      const double course_px = static_cast<double>(kN) / kCourses;
      const double brick_px = static_cast<double>(kN) / kBricksPerCourse;
      for (int y = 0; y < kN; ++y)
      {
        const int course = static_cast<int>(y / course_px);
        const double in_course = y - course * course_px;
        const double stagger = (course % 2) * 0.5 * brick_px;
        for (int x = 0; x < kN; ++x)
        {
          const double xs = std::fmod(x + stagger, static_cast<double>(kN));
          const int brick = static_cast<int>(xs / brick_px);
          const double in_brick = xs - brick * brick_px;
          const bool mortar = in_course < kMortarPx || in_brick < kMortarPx;
          p[static_cast<size_t>(y) * kN + x] =
              mortar ? 1.8f + 0.3f * grain[static_cast<size_t>(y) * kN + x]
                     : shades[course * kBricksPerCourse + brick] * 0.7f +
                           0.5f * grain[static_cast<size_t>(y) * kN + x];
        }
      }
      break;
    }
    case TextureType::kPaintedMetal:
    {
      p = fractalNoise(8, 0.45, rng);
      addScaled(valueNoise(2, rng), 1.0f, &p);
      for (int i = 0; i < kN; ++i)
        for (int w = 0; w < 3; ++w)  // panel seams
          at(&p, i, w) = at(&p, w, i) = -6.0f;
      addSpots(24, 2.0f, 3.0f, -3.0f, rng, &p);  // rivets along nothing in particular
      addScratches(8, 3.0f, rng, &p);
      break;
    }
    case TextureType::kCorrugated:
    {
      constexpr int kRibs = 16;
      p = fractalNoise(16, 0.5, rng);
      for (float& v : p)
        v *= 0.25f;
      for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x)  // the ribs' slopes face the light differently
          p[static_cast<size_t>(y) * kN + x] +=
              static_cast<float>(std::sin(2.0 * kPi * kRibs * x / kN));
      break;
    }
    case TextureType::kWood:
    {
      constexpr int kPlanks = 4;
      const Tile warp = valueNoise(8, rng);
      const Tile grain = fractalNoise(32, 0.5, rng);
      std::uniform_real_distribution<float> plank_shade(-1.0f, 1.0f);
      float shades[kPlanks];
      for (float& s : shades)
        s = plank_shade(*rng);
      p.assign(static_cast<size_t>(kN) * kN, 0.0f);
      for (int y = 0; y < kN; ++y)
      {
        const int plank = y * kPlanks / kN;
        const bool gap = y % (kN / kPlanks) < 4;
        for (int x = 0; x < kN; ++x)
        {
          const size_t i = static_cast<size_t>(y) * kN + x;
          const double phase = 2.0 * kPi * (y * 24.0 / kN + 1.5 * warp[i]);
          p[i] = gap ? -4.0f
                     : shades[plank] + 0.6f * static_cast<float>(std::sin(phase)) + 0.3f * grain[i];
        }
      }
      break;
    }
    case TextureType::kHazard:
    {
      p = fractalNoise(32, 0.5, rng);
      for (float& v : p)
        v *= 0.05f;
      for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x)
          p[static_cast<size_t>(y) * kN + x] += ((x + y) % (kN / 4)) < kN / 8 ? 1.0f : -1.0f;
      break;
    }
    case TextureType::kFlat:
      p = fractalNoise(128, 0.5, rng);
      break;
  }
  return p;
}

void checkSpec(const TextureSpec& spec)
{
  std::ostringstream error;
  if (!(spec.mean_albedo > 0.0 && spec.mean_albedo <= 1.0))
    error << "mean must be in (0, 1] (got " << spec.mean_albedo << ")";
  else if (!(spec.contrast >= 0.0 && spec.contrast <= 2.0))
    error << "contrast must be in [0, 2] (got " << spec.contrast << ")";
  else if (!(spec.tile_m > 0.0 && spec.tile_m <= 1000.0))
    error << "tile_m must be in (0, 1000] (got " << spec.tile_m << ")";
  if (!error.str().empty())
    throw std::invalid_argument("texture " + std::string(toString(spec.type)) + ": " + error.str());
}
}  // namespace

bool textureTypeFromString(const std::string& name, TextureType* type)
{
  for (const TextureName& entry : kTextureNames)
    if (name == entry.name)
    {
      *type = entry.type;
      return true;
    }
  return false;
}

const char* toString(TextureType type)
{
  for (const TextureName& entry : kTextureNames)
    if (type == entry.type)
      return entry.name;
  return "unknown";
}

Texture::Texture(const TextureSpec& spec) : spec_(spec), texels_per_m_(kN / spec.tile_m)
{
  checkSpec(spec);
  std::mt19937 rng(spec.seed);
  Tile p = pattern(spec.type, &rng);
  double sum = 0.0, sum_sq = 0.0;
  for (float v : p)
  {
    sum += v;
    sum_sq += static_cast<double>(v) * v;
  }
  const double mean = sum / p.size();
  const double stddev = std::sqrt(std::max(sum_sq / p.size() - mean * mean, 1e-12));

  // Clipping to [0, 1] (seams, pits) lowers the spread below the configured contrast: scale
  // the pattern until the clipped, quantised albedo has it.
  std::vector<std::uint8_t> base(p.size());
  double gain = spec.contrast;
  for (int iteration = 0; iteration < 6; ++iteration)
  {
    double b_sum = 0.0, b_sum_sq = 0.0;
    for (size_t i = 0; i < p.size(); ++i)
    {
      const double albedo = spec.mean_albedo * (1.0 + gain * (p[i] - mean) / stddev);
      base[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(albedo, 0.0, 1.0)));
      b_sum += base[i];
      b_sum_sq += static_cast<double>(base[i]) * base[i];
    }
    const double b_mean = b_sum / p.size();
    const double b_rms = std::sqrt(std::max(b_sum_sq / p.size() - b_mean * b_mean, 0.0)) / b_mean;
    if (spec.contrast <= 0.0 || b_rms <= 0.0 ||
        std::abs(b_rms - spec.contrast) < 0.02 * spec.contrast)
      break;
    gain *= std::min(spec.contrast / b_rms, 2.0);
  }
  levels_.push_back(std::move(base));
  // Mipmaps, so that distant surfaces average their texture instead of aliasing.
  for (int size = kN / 2; size >= 1; size /= 2)
  {
    const std::vector<std::uint8_t>& fine = levels_.back();
    const int fine_size = size * 2;
    std::vector<std::uint8_t> coarse(static_cast<size_t>(size) * size);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)
      {
        const int sum4 = fine[(2 * y) * fine_size + 2 * x] + fine[(2 * y) * fine_size + 2 * x + 1] +
                         fine[(2 * y + 1) * fine_size + 2 * x] +
                         fine[(2 * y + 1) * fine_size + 2 * x + 1];
        coarse[static_cast<size_t>(y) * size + x] = static_cast<std::uint8_t>((sum4 + 2) / 4);
      }
    levels_.push_back(std::move(coarse));
  }
  for (size_t level = 0; level < levels_.size(); ++level)
    level_scale_.push_back(static_cast<float>(texels_per_m_ / (1 << level)));
}

// --- Scene ----------------------------------------------------------------------------------

int Scene::textureIndex(const TextureSpec& spec)
{
  for (size_t i = 0; i < textures_.size(); ++i)
  {
    const TextureSpec& s = textures_[i]->spec();
    if (s.type == spec.type && s.mean_albedo == spec.mean_albedo && s.contrast == spec.contrast &&
        s.tile_m == spec.tile_m && s.seed == spec.seed)
      return static_cast<int>(i);
  }
  textures_.push_back(std::make_shared<const Texture>(spec));
  return static_cast<int>(textures_.size()) - 1;
}

int Scene::addObject(const std::string& name)
{
  object_names_.push_back(name);
  return static_cast<int>(object_names_.size()) - 1;
}

void Scene::addFace(std::vector<Eigen::Vector3d> corners, const Eigen::Vector3d& u_axis,
                    int texture, bool double_sided, int object)
{
  Face face;
  // Newell's normal: robust for any convex polygon given counter-clockwise.
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < corners.size(); ++i)
    n += corners[i].cross(corners[(i + 1) % corners.size()]);
  face.normal = n.normalized();
  face.texture_u = (u_axis - u_axis.dot(face.normal) * face.normal).normalized();
  face.texture_v = face.normal.cross(face.texture_u);
  // Shift each object's texture by a different amount, so that repeated objects (shelves,
  // crates) do not show the very same pattern, which no real warehouse does.
  const double tile_m = textures_[texture]->spec().tile_m;
  const double shift_u = std::fmod(object * 0.618034, 1.0) * tile_m;
  const double shift_v = std::fmod(object * 0.414214, 1.0) * tile_m;
  face.texture_origin_m = corners[0] - shift_u * face.texture_u - shift_v * face.texture_v;
  face.corners_m = std::move(corners);
  face.texture = texture;
  face.double_sided = double_sided;
  face.object = object;
  faces_.push_back(std::move(face));
}

void Scene::addBox(const BoxSpec& box)
{
  if (!(box.size_m.array() > 0.0).all() || !box.size_m.allFinite() || !box.center_m.allFinite())
    throw std::invalid_argument("box " + box.name + ": size must be positive and finite");
  const int texture = textureIndex(box.texture);
  const int object = addObject(box.name);
  const Eigen::Vector3d h = 0.5 * box.size_m;
  const Eigen::Vector3d ex = box.rotation.col(0), ey = box.rotation.col(1),
                        ez = box.rotation.col(2);
  // (normal, u, v) with u x v = normal; u horizontal and v up on the side faces.
  struct Side
  {
    Eigen::Vector3d n, u, v;
    double hn, hu, hv;
  };
  const Side sides[] = {{ex, ey, ez, h.x(), h.y(), h.z()},  {-ex, -ey, ez, h.x(), h.y(), h.z()},
                        {ey, -ex, ez, h.y(), h.x(), h.z()}, {-ey, ex, ez, h.y(), h.x(), h.z()},
                        {ez, ex, ey, h.z(), h.x(), h.y()},  {-ez, ex, -ey, h.z(), h.x(), h.y()}};
  for (const Side& s : sides)
  {
    const Eigen::Vector3d c = box.center_m + s.hn * s.n;
    addFace({c - s.hu * s.u - s.hv * s.v, c + s.hu * s.u - s.hv * s.v, c + s.hu * s.u + s.hv * s.v,
             c - s.hu * s.u + s.hv * s.v},
            s.u, texture, false, object);
  }
}

void Scene::addRectangle(const RectangleSpec& r)
{
  const Eigen::Vector3d u = r.axis_u.normalized(), v = r.axis_v.normalized();
  if (!(r.size_u_m > 0.0 && r.size_v_m > 0.0) || !r.center_m.allFinite() ||
      r.axis_u.norm() < 1e-9 || r.axis_v.norm() < 1e-9 || std::abs(u.dot(v)) > 1e-3)
    throw std::invalid_argument("rectangle " + r.name +
                                ": axes must be orthogonal and sizes positive");
  const int texture = textureIndex(r.texture);
  const int object = addObject(r.name);
  const double hu = 0.5 * r.size_u_m, hv = 0.5 * r.size_v_m;
  addFace({r.center_m - hu * u - hv * v, r.center_m + hu * u - hv * v, r.center_m + hu * u + hv * v,
           r.center_m - hu * u + hv * v},
          u, texture, true, object);
}

void Scene::addCylinder(const CylinderSpec& c)
{
  if (!(c.radius_m > 0.0 && c.height_m > 0.0 && c.segments >= 3 && c.segments <= 256) ||
      !c.base_center_m.allFinite())
    throw std::invalid_argument("cylinder " + c.name +
                                ": radius and height must be > 0, segments in [3, 256]");
  const int texture = textureIndex(c.texture);
  const int object = addObject(c.name);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ() * c.height_m;
  std::vector<Eigen::Vector3d> rim(c.segments);
  for (int i = 0; i < c.segments; ++i)
  {
    const double a = 2.0 * kPi * i / c.segments;
    rim[i] = c.base_center_m + c.radius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  }
  for (int i = 0; i < c.segments; ++i)
  {
    const Eigen::Vector3d& p0 = rim[i];
    const Eigen::Vector3d& p1 = rim[(i + 1) % c.segments];
    addFace({p0, p1, p1 + up, p0 + up}, p1 - p0, texture, false, object);
  }
  // The rim runs counter-clockwise seen from above: as is for the top cap, reversed for the
  // bottom one.
  std::vector<Eigen::Vector3d> top = rim;
  for (Eigen::Vector3d& p : top)
    p += up;
  addFace(top, Eigen::Vector3d::UnitX(), texture, false, object);
  addFace(std::vector<Eigen::Vector3d>(rim.rbegin(), rim.rend()), Eigen::Vector3d::UnitX(), texture,
          false, object);
}

void Scene::setLighting(const Lighting& lighting)
{
  lighting_ = lighting;
  lighting_.direction_to_light.normalize();
}

void Scene::transform(const Eigen::Isometry3d& T_new_old)
{
  const Eigen::Matrix3d R = T_new_old.rotation();
  for (Face& face : faces_)
  {
    for (Eigen::Vector3d& p : face.corners_m)
      p = T_new_old * p;
    face.normal = R * face.normal;
    face.texture_u = R * face.texture_u;
    face.texture_v = R * face.texture_v;
    face.texture_origin_m = T_new_old * face.texture_origin_m;
  }
  lighting_.direction_to_light = R * lighting_.direction_to_light;
}

double distanceToFace(const Face& face, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d& n = face.normal;
  const double height = (p - face.corners_m[0]).dot(n);
  const Eigen::Vector3d q = p - height * n;
  bool inside = true;
  double edge_distance = std::numeric_limits<double>::infinity();
  const size_t count = face.corners_m.size();
  for (size_t i = 0; i < count; ++i)
  {
    const Eigen::Vector3d& a = face.corners_m[i];
    const Eigen::Vector3d& b = face.corners_m[(i + 1) % count];
    // Counter-clockwise seen from the normal: the projection is inside left of every edge.
    if ((b - a).cross(q - a).dot(n) < 0.0)
      inside = false;
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    edge_distance = std::min(edge_distance, (p - (a + t * (b - a))).norm());
  }
  return inside ? std::abs(height) : edge_distance;
}

double Scene::distance(const Eigen::Vector3d& p_m, const std::string& object_prefix) const
{
  double best = std::numeric_limits<double>::infinity();
  for (const Face& face : faces_)
    if (object_prefix.empty() || object_names_[face.object].rfind(object_prefix, 0) == 0)
      best = std::min(best, distanceToFace(face, p_m));
  return best;
}

double Scene::clearance(const Eigen::Vector3d& p_m, double min_height_m, std::string* object) const
{
  double best = std::numeric_limits<double>::infinity();
  const Face* nearest = nullptr;
  for (const Face& face : faces_)
    if (std::any_of(face.corners_m.begin(), face.corners_m.end(),
                    [min_height_m](const Eigen::Vector3d& c) { return c.z() >= min_height_m; }))
    {
      const double d = distanceToFace(face, p_m);
      if (d < best)
      {
        best = d;
        nearest = &face;
      }
    }
  if (!nearest)
    return best;
  if (object)
    *object = object_names_[nearest->object];
  // Behind the nearest face of a convex solid: inside it.
  const bool inside =
      !nearest->double_sided && (p_m - nearest->corners_m.front()).dot(nearest->normal) < 0.0;
  return inside ? -best : best;
}

double Scene::shade(const Eigen::Vector3d& normal) const
{
  return lighting_.ambient +
         lighting_.directional * std::max(0.0, normal.dot(lighting_.direction_to_light));
}

// --- YAML -----------------------------------------------------------------------------------

namespace
{
// Where an error happened: "warehouse.yaml: objects[3] (pillar)".
class Context
{
public:
  explicit Context(std::string where) : where_(std::move(where)) {}
  Context child(const std::string& what) const
  {
    return Context(where_ + ": " + what);
  }
  [[noreturn]] void fail(const std::string& message) const
  {
    throw SceneError(where_ + ": " + message);
  }

private:
  std::string where_;
};

void checkKeys(const YAML::Node& node, const std::set<std::string>& allowed, const Context& ctx)
{
  if (!node.IsMap())
    ctx.fail("must be a map");
  for (const auto& entry : node)
  {
    const std::string key = entry.first.as<std::string>();
    if (!allowed.count(key))
    {
      std::string list;
      for (const std::string& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      ctx.fail("unknown key '" + key + "' (expected one of: " + list + ")");
    }
  }
}

double readNumber(const YAML::Node& node, const std::string& key, const Context& ctx)
{
  const YAML::Node value = node[key];
  double result = 0.0;
  try
  {
    result = value.as<double>();
  }
  catch (const YAML::Exception&)
  {
    ctx.fail(key + " must be a number");
  }
  if (!std::isfinite(result))
    ctx.fail(key + " must be finite");
  return result;
}

double readNumber(const YAML::Node& node, const std::string& key, double fallback,
                  const Context& ctx)
{
  return node[key] ? readNumber(node, key, ctx) : fallback;
}

Eigen::Vector3d readVector(const YAML::Node& node, const std::string& key, const Context& ctx)
{
  const YAML::Node value = node[key];
  if (!value)
    ctx.fail("missing " + key);
  if (!value.IsSequence() || value.size() != 3)
    ctx.fail(key + " must be a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
  {
    try
    {
      v[i] = value[i].as<double>();
    }
    catch (const YAML::Exception&)
    {
      ctx.fail(key + " must be a list of 3 numbers");
    }
  }
  if (!v.allFinite())
    ctx.fail(key + " must be finite");
  return v;
}

TextureSpec readTextureSpec(const YAML::Node& node, const Context& ctx)
{
  checkKeys(node, {"type", "mean", "contrast", "tile_m", "seed"}, ctx);
  TextureSpec spec;
  if (!node["type"])
    ctx.fail("missing type");
  const std::string type = node["type"].as<std::string>();
  if (!textureTypeFromString(type, &spec.type))
    ctx.fail("unknown texture type '" + type +
             "' (expected concrete, floor, brick, painted_metal, corrugated, wood, hazard or "
             "flat)");
  spec.mean_albedo = readNumber(node, "mean", spec.mean_albedo, ctx);
  spec.contrast = readNumber(node, "contrast", spec.contrast, ctx);
  spec.tile_m = readNumber(node, "tile_m", spec.tile_m, ctx);
  const double seed = readNumber(node, "seed", 1.0, ctx);
  if (seed < 0.0 || seed > 4294967295.0 || seed != std::floor(seed))
    ctx.fail("seed must be an integer in [0, 2^32)");
  spec.seed = static_cast<std::uint32_t>(seed);
  try
  {
    checkSpec(spec);
  }
  catch (const std::invalid_argument& e)
  {
    ctx.fail(e.what());
  }
  return spec;
}

Eigen::Isometry3d readOrigin(const YAML::Node& node, const Context& ctx)
{
  checkKeys(node, {"x", "y", "z", "yaw_deg"}, ctx);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() =
      Eigen::Vector3d(readNumber(node, "x", 0.0, ctx), readNumber(node, "y", 0.0, ctx),
                      readNumber(node, "z", 0.0, ctx));
  T.linear() = Eigen::AngleAxisd(readNumber(node, "yaw_deg", 0.0, ctx) * kPi / 180.0,
                                 Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return T;
}

Eigen::Matrix3d readRotation(const YAML::Node& node, const Context& ctx)
{
  if (node["yaw_deg"] && node["rpy_deg"])
    ctx.fail("give yaw_deg or rpy_deg, not both");
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (node["yaw_deg"])
    rpy.z() = readNumber(node, "yaw_deg", ctx);
  if (node["rpy_deg"])
    rpy = readVector(node, "rpy_deg", ctx);
  rpy *= kPi / 180.0;
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Adds `count` copies of spec, `step` apart, named name[k] when there is more than one.
template <typename Spec, typename Add>
void addRepeated(const Spec& spec, Eigen::Vector3d Spec::*position, const std::string& name,
                 int count, const Eigen::Vector3d& step, Add add)
{
  for (int k = 0; k < count; ++k)
  {
    Spec copy = spec;
    copy.name = count > 1 ? name + "[" + std::to_string(k) + "]" : name;
    copy.*position += k * step;
    add(copy);
  }
}

void addObject(const YAML::Node& node, const std::map<std::string, TextureSpec>& textures,
               const Context& ctx, Scene* scene)
{
  if (!node.IsMap())
    ctx.fail("must be a map");
  if (!node["type"])
    ctx.fail("missing type (box, rectangle or cylinder)");
  const std::string type = node["type"].as<std::string>();
  const std::string name = node["name"] ? node["name"].as<std::string>() : std::string();

  TextureSpec texture;
  const YAML::Node texture_node = node["texture"];
  if (!texture_node)
    ctx.fail("missing texture");
  if (texture_node.IsScalar())
  {
    const auto found = textures.find(texture_node.as<std::string>());
    if (found == textures.end())
      ctx.fail("texture '" + texture_node.as<std::string>() + "' is not defined in textures");
    texture = found->second;
  }
  else
  {
    texture = readTextureSpec(texture_node, ctx.child("texture"));
  }

  int count = 1;
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  if (node["repeat"])
  {
    const Context rctx = ctx.child("repeat");
    checkKeys(node["repeat"], {"count", "step"}, rctx);
    const double c = readNumber(node["repeat"], "count", rctx);
    if (c < 1.0 || c > 1000.0 || c != std::floor(c))
      rctx.fail("count must be an integer in [1, 1000]");
    count = static_cast<int>(c);
    step = readVector(node["repeat"], "step", rctx);
  }

  try
  {
    if (type == "box")
    {
      checkKeys(node, {"type", "name", "center", "size", "yaw_deg", "rpy_deg", "texture", "repeat"},
                ctx);
      BoxSpec box;
      box.center_m = readVector(node, "center", ctx);
      box.size_m = readVector(node, "size", ctx);
      if (!(box.size_m.array() > 0.0).all())
        ctx.fail("size must have 3 positive numbers");
      box.rotation = readRotation(node, ctx);
      box.texture = texture;
      addRepeated(box, &BoxSpec::center_m, name, count, step,
                  [scene](const BoxSpec& b) { scene->addBox(b); });
    }
    else if (type == "rectangle")
    {
      checkKeys(node, {"type", "name", "center", "axis_u", "axis_v", "size", "texture", "repeat"},
                ctx);
      RectangleSpec r;
      r.center_m = readVector(node, "center", ctx);
      r.axis_u = readVector(node, "axis_u", ctx);
      r.axis_v = readVector(node, "axis_v", ctx);
      if (r.axis_u.norm() < 1e-9 || r.axis_v.norm() < 1e-9 ||
          std::abs(r.axis_u.normalized().dot(r.axis_v.normalized())) > 1e-3)
        ctx.fail("axis_u and axis_v must be non-zero and orthogonal");
      const YAML::Node size = node["size"];
      if (!size || !size.IsSequence() || size.size() != 2)
        ctx.fail("size must be a list of 2 positive numbers [along axis_u, along axis_v]");
      r.size_u_m = size[0].as<double>();
      r.size_v_m = size[1].as<double>();
      if (!(r.size_u_m > 0.0 && r.size_v_m > 0.0))
        ctx.fail("size must be a list of 2 positive numbers [along axis_u, along axis_v]");
      r.texture = texture;
      addRepeated(r, &RectangleSpec::center_m, name, count, step,
                  [scene](const RectangleSpec& spec) { scene->addRectangle(spec); });
    }
    else if (type == "cylinder")
    {
      checkKeys(node, {"type", "name", "base", "radius", "height", "segments", "texture", "repeat"},
                ctx);
      CylinderSpec c;
      c.base_center_m = readVector(node, "base", ctx);
      c.radius_m = readNumber(node, "radius", ctx);
      c.height_m = readNumber(node, "height", ctx);
      const double segments = readNumber(node, "segments", 24.0, ctx);
      if (!(c.radius_m > 0.0 && c.height_m > 0.0))
        ctx.fail("radius and height must be > 0");
      if (segments < 3.0 || segments > 256.0 || segments != std::floor(segments))
        ctx.fail("segments must be an integer in [3, 256]");
      c.segments = static_cast<int>(segments);
      c.texture = texture;
      addRepeated(c, &CylinderSpec::base_center_m, name, count, step,
                  [scene](const CylinderSpec& spec) { scene->addCylinder(spec); });
    }
    else
    {
      ctx.fail("unknown type '" + type + "' (expected box, rectangle or cylinder)");
    }
  }
  catch (const YAML::Exception& e)
  {
    ctx.fail(std::string("malformed value: ") + e.what());
  }
  catch (const std::invalid_argument& e)
  {
    ctx.fail(e.what());
  }
}
}  // namespace

Scene parseScene(const std::string& yaml_text, const std::string& origin, const std::string& source)
{
  const Context ctx(source);
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    ctx.fail(std::string("not valid YAML: ") + e.what());
  }
  checkKeys(root, {"name", "lighting", "textures", "origins", "objects"}, ctx);

  Scene scene;
  if (root["lighting"])
  {
    const Context lctx = ctx.child("lighting");
    checkKeys(root["lighting"], {"ambient", "directional", "direction_to_light"}, lctx);
    Lighting lighting;
    lighting.ambient = readNumber(root["lighting"], "ambient", lighting.ambient, lctx);
    lighting.directional = readNumber(root["lighting"], "directional", lighting.directional, lctx);
    if (root["lighting"]["direction_to_light"])
      lighting.direction_to_light = readVector(root["lighting"], "direction_to_light", lctx);
    if (lighting.ambient < 0.0 || lighting.directional < 0.0 ||
        lighting.direction_to_light.norm() < 1e-9)
      lctx.fail("ambient and directional must be >= 0, direction_to_light non-zero");
    scene.setLighting(lighting);
  }

  std::map<std::string, TextureSpec> textures;
  if (root["textures"])
  {
    if (!root["textures"].IsMap())
      ctx.fail("textures must be a map of name: {type, mean, contrast, tile_m, seed}");
    for (const auto& entry : root["textures"])
    {
      const std::string name = entry.first.as<std::string>();
      textures[name] = readTextureSpec(entry.second, ctx.child("textures/" + name));
    }
  }

  const YAML::Node objects = root["objects"];
  if (!objects || !objects.IsSequence() || objects.size() == 0)
    ctx.fail("objects must be a non-empty list");
  for (size_t i = 0; i < objects.size(); ++i)
  {
    std::string label = "objects[" + std::to_string(i) + "]";
    if (objects[i].IsMap() && objects[i]["name"])
      label += " (" + objects[i]["name"].as<std::string>() + ")";
    addObject(objects[i], textures, ctx.child(label), &scene);
  }

  if (!origin.empty())
  {
    const YAML::Node origins = root["origins"];
    if (!origins || !origins[origin])
    {
      std::string list;
      if (origins && origins.IsMap())
        for (const auto& entry : origins)
          list += (list.empty() ? "" : ", ") + entry.first.as<std::string>();
      ctx.fail("origin '" + origin +
               "' is not in origins (have: " + (list.empty() ? "none" : list) + ")");
    }
    const Eigen::Isometry3d T_scene_map =
        readOrigin(origins[origin], ctx.child("origins/" + origin));
    scene.transform(T_scene_map.inverse());
  }
  return scene;
}

Scene loadScene(const std::string& path, const std::string& origin)
{
  std::ifstream file(path);
  if (!file)
    throw SceneError(path + ": cannot read the scene file");
  std::stringstream text;
  text << file.rdbuf();
  return parseScene(text.str(), origin, path);
}

}  // namespace sim
}  // namespace surface_teleop
