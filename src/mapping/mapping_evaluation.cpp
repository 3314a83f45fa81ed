#include "surface_teleop/mapping/mapping_evaluation.h"

#include "surface_teleop/sim/stereo_renderer.h"
#include "surface_teleop/vision/elas_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace surface_teleop
{
namespace mapping
{
namespace
{
// The stereo_depth node's search range (src/ros/vision_stereo_depth.cpp): down to 0.76 m.
constexpr int kNodeDispMaxPx = 95;
constexpr double kNearM = 0.05;  // "within 5 cm"
constexpr double kSampleStepM = 0.02;

// Vertices binned in 5 cm cells: "is there a vertex within 5 cm" looks at 27 cells.
class VertexGrid
{
public:
  explicit VertexGrid(const std::vector<Eigen::Vector3f>& vertices)
  {
    for (const Eigen::Vector3f& p : vertices)
      cells_[packIndex(cellOf(p.cast<double>()))].push_back(p);
  }

  bool anyWithin(const Eigen::Vector3d& p, double radius_m) const
  {
    const GridIndex c = cellOf(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const auto it = cells_.find(packIndex(c + GridIndex(dx, dy, dz)));
          if (it == cells_.end())
            continue;
          for (const Eigen::Vector3f& v : it->second)
            if ((v.cast<double>() - p).norm() <= radius_m)
              return true;
        }
    return false;
  }

private:
  static GridIndex cellOf(const Eigen::Vector3d& p)
  {
    return GridIndex(static_cast<int>(std::floor(p.x() / kNearM)),
                     static_cast<int>(std::floor(p.y() / kNearM)),
                     static_cast<int>(std::floor(p.z() / kNearM)));
  }

  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3f>> cells_;
};

// Points kSampleStepM apart on a convex face.
std::vector<Eigen::Vector3d> sampleFace(const sim::Face& face)
{
  const Eigen::Vector3d& o = face.corners_m[0];
  const Eigen::Vector3d e1 = (face.corners_m[1] - o).normalized();
  const Eigen::Vector3d e2 = face.normal.cross(e1);
  double min1 = 0.0, max1 = 0.0, min2 = 0.0, max2 = 0.0;
  for (const Eigen::Vector3d& c : face.corners_m)
  {
    min1 = std::min(min1, (c - o).dot(e1));
    max1 = std::max(max1, (c - o).dot(e1));
    min2 = std::min(min2, (c - o).dot(e2));
    max2 = std::max(max2, (c - o).dot(e2));
  }
  std::vector<Eigen::Vector3d> samples;
  for (double a = min1 + 0.5 * kSampleStepM; a < max1; a += kSampleStepM)
    for (double b = min2 + 0.5 * kSampleStepM; b < max2; b += kSampleStepM)
    {
      const Eigen::Vector3d p = o + a * e1 + b * e2;
      if (sim::distanceToFace(face, p) < 1e-9)
        samples.push_back(p);
    }
  return samples;
}

bool seenBy(const MappingFrame& frame, const Eigen::Vector3d& p_M, const Eigen::Vector3d& normal_M,
            double max_depth_m)
{
  const Eigen::Vector3d camera_M = frame.T_M_C.translation();
  if (normal_M.dot(camera_M - p_M) <= 0.0)
    return false;
  const Eigen::Vector3d p_C = frame.T_M_C.inverse() * p_M;
  if (p_C.z() < 0.3 || p_C.z() > max_depth_m)
    return false;
  const DepthImage& d = frame.depth;
  const int u = static_cast<int>(std::lround(d.fx_px * p_C.x() / p_C.z() + d.cx_px));
  const int v = static_cast<int>(std::lround(d.fy_px * p_C.y() / p_C.z() + d.cy_px));
  if (u < 0 || v < 0 || u >= d.width_px || v >= d.height_px)
    return false;
  // Not hidden: the true depth at its pixel is its own (within the pixel's footprint).
  const float true_z = frame.true_depth_m[static_cast<std::size_t>(v) * d.width_px + u];
  return std::abs(true_z - p_C.z()) < kNearM;
}
}  // namespace

std::vector<MappingFrame> orbitFrames(const std::string& source_dir, const OrbitSpec& orbit,
                                      std::shared_ptr<const sim::Scene>* scene_out)
{
  auto scene = std::make_shared<const sim::Scene>(
      sim::loadScene(source_dir + "/config/scenes/warehouse.yaml", "cylinder"));
  if (scene_out)
    *scene_out = scene;
  sim::StereoRenderer::Config camera;  // the camera block of config/m100_sim.yaml
  camera.gain_jitter = 0.02;
  camera.right_gain_ratio = 0.97;
  camera.noise_stddev_gray = 1.5;
  camera.optical_blur_sigma_px = 0.5;
  sim::StereoRenderer renderer(scene, camera);
  vision::ElasConfig matcher_config = vision::ElasConfig::fromPreset(vision::ElasPreset::kRobotics);
  matcher_config.disp_max_px = kNodeDispMaxPx;
  vision::ElasMatcher matcher(matcher_config);
  const sim::StereoRenderer::Intrinsics k = renderer.intrinsics();
  const Eigen::Isometry3d T_B_L = sim::StereoRig().leftInBase();

  std::vector<MappingFrame> frames;
  cv::Mat disparity;
  for (int i = 0; i < orbit.frames; ++i)
  {
    const double s = orbit.frames > 1 ? static_cast<double>(i) / (orbit.frames - 1) : 0.0;
    const double angle = (orbit.start_deg + s * orbit.arc_deg) * M_PI / 180.0;
    Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
    T_M_B.translation() =
        Eigen::Vector3d(orbit.radius_m * std::cos(angle), orbit.radius_m * std::sin(angle),
                        orbit.start_height_m + s * (orbit.end_height_m - orbit.start_height_m));
    T_M_B.linear() = Eigen::AngleAxisd(angle + M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    MappingFrame frame;
    frame.T_M_C = T_M_B * T_B_L;
    const sim::StereoRenderer::Frame pair = renderer.render(frame.T_M_C);
    matcher.match(pair.left, pair.right, &disparity);
    frame.depth = depthFromDisparity(disparity.ptr<float>(), disparity.cols, disparity.rows,
                                     static_cast<int>(disparity.step1()), k.fx_px, k.fy_px, k.cx_px,
                                     k.cy_px, camera.baseline_m, 0.3, orbit.max_depth_m);
    frame.true_depth_m.assign(pair.depth_left_m.ptr<float>(),
                              pair.depth_left_m.ptr<float>() + pair.depth_left_m.total());
    frames.push_back(std::move(frame));
  }
  return frames;
}

MeshAccuracy evaluateMesh(const BlockMesher& mesher, const sim::Scene& scene,
                          const std::vector<MappingFrame>& frames, const std::string& structure,
                          double max_depth_m)
{
  std::vector<Eigen::Vector3f> vertices;
  for (const auto& entry : mesher.meshes())
    vertices.insert(vertices.end(), entry.second.triangles_m.begin(),
                    entry.second.triangles_m.end());
  return evaluateVertices(vertices, scene, frames, structure, max_depth_m);
}

MeshAccuracy evaluateVertices(const std::vector<Eigen::Vector3f>& vertices, const sim::Scene& scene,
                              const std::vector<MappingFrame>& frames, const std::string& structure,
                              double max_depth_m)
{
  MeshAccuracy result;
  double sum_sq = 0.0;
  std::size_t near = 0;
  std::vector<double> object_sum_sq(scene.objectNames().size(), 0.0);
  std::vector<std::size_t> object_vertices(scene.objectNames().size(), 0);
  // The nearest face, exactly, without measuring every face: a face's bounding box is never
  // farther than the face, and the previous vertex's nearest face (a mesh's vertices come in
  // neighbourhoods) gives a tight first bound.
  const std::vector<sim::Face>& faces = scene.faces();
  std::vector<Eigen::AlignedBox3d> boxes(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const Eigen::Vector3d& c : faces[f].corners_m)
      boxes[f].extend(c);
  std::size_t hint = 0;
  for (const Eigen::Vector3f& vertex : vertices)
  {
    const Eigen::Vector3d p = vertex.cast<double>();
    double d = faces.empty() ? std::numeric_limits<double>::infinity()
                             : sim::distanceToFace(faces[hint], p);
    std::size_t nearest = hint;
    for (std::size_t f = 0; f < faces.size(); ++f)
    {
      if (f == hint || boxes[f].exteriorDistance(p) >= d)
        continue;
      const double to_face = sim::distanceToFace(faces[f], p);
      if (to_face < d)
      {
        d = to_face;
        nearest = f;
      }
    }
    hint = nearest;
    const int object = faces.empty() ? 0 : faces[nearest].object;
    sum_sq += d * d;
    near += d <= kNearM;
    object_sum_sq[object] += d * d;
    ++object_vertices[object];
    ++result.vertices;
  }
  if (result.vertices > 0)
  {
    result.rms_m = std::sqrt(sum_sq / result.vertices);
    result.within_5cm = static_cast<double>(near) / result.vertices;
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < object_vertices.size(); ++i)
    if (object_vertices[i] > 0)
      order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return object_sum_sq[a] > object_sum_sq[b]; });
  for (const std::size_t i : order)
    result.by_object.push_back({scene.objectNames()[i], object_vertices[i],
                                std::sqrt(object_sum_sq[i] / object_vertices[i])});

  const VertexGrid grid(vertices);
  std::size_t covered = 0;
  for (const sim::Face& face : scene.faces())
  {
    if (scene.objectNames()[face.object].rfind(structure, 0) != 0)
      continue;
    for (const Eigen::Vector3d& p : sampleFace(face))
    {
      bool seen = false;
      for (const MappingFrame& frame : frames)
        if ((seen = seenBy(frame, p, face.normal, max_depth_m)))
          break;
      if (!seen)
        continue;
      ++result.seen_samples;
      covered += grid.anyWithin(p, kNearM);
    }
  }
  if (result.seen_samples > 0)
    result.coverage = static_cast<double>(covered) / result.seen_samples;
  return result;
}

std::vector<MappingFrame> trueDepthViews(std::shared_ptr<const sim::Scene> scene,
                                         const std::vector<Eigen::Isometry3d>& T_M_C)
{
  sim::StereoRenderer renderer(std::move(scene), sim::StereoRenderer::Config{});
  const sim::StereoRenderer::Intrinsics k = renderer.intrinsics();
  std::vector<MappingFrame> views;
  cv::Mat radiance, depth;
  for (const Eigen::Isometry3d& pose : T_M_C)
  {
    MappingFrame view;
    view.T_M_C = pose;
    view.depth.width_px = renderer.config().width_px;
    view.depth.height_px = renderer.config().height_px;
    view.depth.fx_px = k.fx_px;
    view.depth.fy_px = k.fy_px;
    view.depth.cx_px = k.cx_px;
    view.depth.cy_px = k.cy_px;
    renderer.renderView(pose, &radiance, &depth);
    view.true_depth_m.assign(depth.ptr<float>(), depth.ptr<float>() + depth.total());
    views.push_back(std::move(view));
  }
  return views;
}

bool verticalStructure(const sim::Scene& scene, const std::string& object,
                       VerticalStructure* structure)
{
  const std::vector<std::string>& names = scene.objectNames();
  const auto it = std::find(names.begin(), names.end(), object);
  if (it == names.end())
    return false;
  const int index = static_cast<int>(it - names.begin());
  Eigen::AlignedBox3d box;
  for (const sim::Face& face : scene.faces())
    if (face.object == index)
      for (const Eigen::Vector3d& c : face.corners_m)
        box.extend(c);
  if (box.isEmpty())
    return false;
  structure->axis_m = box.center().head<2>();
  structure->bottom_m = box.min().z();
  structure->top_m = box.max().z();
  structure->radius_m = 0.0;
  for (const sim::Face& face : scene.faces())
    if (face.object == index)
      for (const Eigen::Vector3d& c : face.corners_m)
        structure->radius_m =
            std::max(structure->radius_m, (c.head<2>() - structure->axis_m).norm());
  return true;
}

}  // namespace mapping
}  // namespace surface_teleop
