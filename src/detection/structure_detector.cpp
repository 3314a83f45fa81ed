#include "surface_teleop/detection/structure_detector.h"
#include "surface_teleop/detection/front_layer.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace surface_teleop
{
namespace detection
{
namespace
{
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
constexpr double kPi = 3.14159265358979323846;

double deg(double degrees)
{
  return degrees * kPi / 180.0;
}

Eigen::Vector2d horizontalUnit(const Eigen::Vector3d& v)
{
  const Eigen::Vector2d h(v.x(), v.y());
  return h.norm() > 1e-9 ? Eigen::Vector2d(h.normalized()) : Eigen::Vector2d::UnitX();
}

double median(std::vector<double> values)
{
  if (values.empty())
    return std::nan("");
  const auto mid = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

double quantile(std::vector<double> values, double q)
{
  if (values.empty())
    return std::nan("");
  const auto k = values.begin() + static_cast<long>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), k, values.end());
  return *k;
}

// How far a point may be from the model, and the inliers' RMS a good fit stays within, for a
// structure at `distance_m` from the sensor (the stereo noise grows as its square).
struct Tolerance
{
  double inlier_m;
  double max_rms_m;
};

Tolerance toleranceAt(double distance_m, const StructureDetector::Config& c)
{
  const double sigma_m = c.depth_noise_at_1m_m * distance_m * distance_m;
  return {std::max(c.inlier_distance_m, c.inlier_noise_sigmas * sigma_m),
          std::max(c.max_rms_residual_m, c.max_rms_noise_sigmas * sigma_m)};
}

// Distances of the cluster's points to a model -> the quality the operator sees.
FitQuality qualityOf(const std::vector<double>& distances, const Tolerance& tolerance,
                     const StructureDetector::Config& c)
{
  FitQuality q;
  q.points = distances.size();
  double sum_sq = 0.0, truncated = 0.0;
  for (double d : distances)
  {
    if (d <= tolerance.inlier_m)
    {
      ++q.inliers;
      sum_sq += d * d;
    }
    truncated += std::min(d, tolerance.inlier_m) * std::min(d, tolerance.inlier_m);
  }
  q.truncated_mse_m2 = q.points ? truncated / static_cast<double>(q.points) : 0.0;
  q.inlier_share = q.points ? static_cast<double>(q.inliers) / static_cast<double>(q.points) : 0.0;
  q.rms_residual_m = q.inliers ? std::sqrt(sum_sq / static_cast<double>(q.inliers)) : 0.0;
  q.good = q.inlier_share >= c.min_inlier_share && q.rms_residual_m <= tolerance.max_rms_m;
  return q;
}

Normals::Ptr normalsOf(const Cloud::Ptr& cloud, const Eigen::Vector3d& sensor_M, double radius_m)
{
  Normals::Ptr normals(new Normals);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  estimation.setSearchMethod(tree);
  estimation.setRadiusSearch(radius_m);
  estimation.setViewPoint(static_cast<float>(sensor_M.x()), static_cast<float>(sensor_M.y()),
                          static_cast<float>(sensor_M.z()));
  estimation.setInputCloud(cloud);
  estimation.compute(*normals);
  return normals;
}

// Finite points within range, down-sampled, the floor found and removed.
struct Prepared
{
  Cloud::Ptr structure{new Cloud};
  std::size_t input_points = 0;
  bool floor_found = false;
  double floor_z_m = 0.0;
};

Prepared prepare(const Cloud& cloud_M, const Eigen::Vector3d& sensor_M,
                 const StructureDetector::Config& c)
{
  Prepared out;
  out.input_points = cloud_M.size();
  Cloud::Ptr in_range(new Cloud);
  in_range->reserve(cloud_M.size());
  const double max_sq = c.max_range_m * c.max_range_m;
  for (const auto& p : cloud_M)
  {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    if ((p.getVector3fMap().cast<double>() - sensor_M).squaredNorm() <= max_sq)
      in_range->push_back(p);
  }
  if (in_range->empty())
    return out;
  Cloud::Ptr sampled(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in_range);
  const auto leaf = static_cast<float>(c.voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*sampled);

  // The floor: a horizontal plane below the sensor (a low ceiling or a table top is not).
  pcl::SACSegmentation<pcl::PointXYZ> floor_fit;
  floor_fit.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  floor_fit.setMethodType(pcl::SAC_RANSAC);
  floor_fit.setAxis(Eigen::Vector3f::UnitZ());
  floor_fit.setEpsAngle(deg(c.floor_max_tilt_deg));
  floor_fit.setDistanceThreshold(c.floor_distance_m);
  floor_fit.setMaxIterations(c.ransac_iterations);
  floor_fit.setOptimizeCoefficients(true);
  // Near the prior, the points of horizontal surfaces only: the feet of the walls around make a
  // horizontal slab of points too, with more of them than the grazing floor.
  Cloud::Ptr band(new Cloud);
  for (const auto& p : *sampled)
  {
    if (std::abs(p.z - c.floor_prior_z_m) <= c.floor_search_band_m)
      band->push_back(p);
  }
  Cloud::Ptr near_floor(new Cloud);
  if (!band->empty())
  {
    const Normals::Ptr normals = normalsOf(band, sensor_M, 2.0 * c.normal_radius_m);
    for (std::size_t i = 0; i < band->size(); ++i)
    {
      if (std::abs((*normals)[i].normal_z) >= std::cos(deg(30.0)))
        near_floor->push_back((*band)[i]);
    }
  }
  floor_fit.setInputCloud(near_floor);
  pcl::PointIndices floor_inliers;
  pcl::ModelCoefficients floor_model;
  if (near_floor->size() >= 3)
    floor_fit.segment(floor_inliers, floor_model);
  if (floor_inliers.indices.size() >= static_cast<std::size_t>(c.min_cluster_points) &&
      floor_model.values.size() == 4 && std::abs(floor_model.values[2]) > 1e-6)
  {
    // The inliers' median height: a slight tilt extrapolated over metres would move it.
    std::vector<double> heights;
    heights.reserve(floor_inliers.indices.size());
    for (int i : floor_inliers.indices)
      heights.push_back((*near_floor)[i].z);
    const double z = median(heights);
    if (z < sensor_M.z())
    {
      out.floor_found = true;
      out.floor_z_m = z;
    }
  }
  const double keep_above = out.floor_found ? out.floor_z_m + c.floor_clearance_m : -1e300;
  for (const auto& p : *sampled)
  {
    if (p.z > keep_above)
      out.structure->push_back(p);
  }
  return out;
}

// A result that carries what the preparation found (before any fit).
DetectionResult resultOf(const Prepared& prepared)
{
  DetectionResult result;
  result.input_points = prepared.input_points;
  result.structure_points = prepared.structure->size();
  result.floor_found = prepared.floor_found;
  result.floor_z_m = prepared.floor_z_m;
  return result;
}

std::vector<pcl::PointIndices> clustersOf(const Cloud::Ptr& cloud, double tolerance_m,
                                          int min_points)
{
  std::vector<pcl::PointIndices> clusters;
  if (cloud->size() < static_cast<std::size_t>(min_points))
    return clusters;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(tolerance_m);
  extraction.setMinClusterSize(min_points);
  extraction.setMaxClusterSize(static_cast<int>(cloud->size()));
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  extraction.extract(clusters);
  return clusters;
}

// The extent of values per horizontal slice (a slice of 10 values or more, trimmed by 2 % at
// each end: a stray point off the edge does not widen it), the median over the slices; false
// with fewer than two such slices.
bool sliceExtent(const std::map<long, std::vector<double>>& slices, double* lo, double* hi)
{
  std::vector<double> los, his;
  for (const auto& [slice, values] : slices)
  {
    if (values.size() >= 10)
    {
      los.push_back(quantile(values, 0.02));
      his.push_back(quantile(values, 0.98));
    }
  }
  if (los.size() < 2)
    return false;
  *lo = median(los);
  *hi = median(his);
  return true;
}

// The cluster's silhouette seen from the sensor: the tangents of the bearings of its two edges
// relative to `view` (horizontal, unit, from the sensor), per horizontal slice trimmed by 2 %, the
// median over the slices. Stereo places the image-space edges to a pixel, while the depth
// of the points along them is off by decimetres (flying pixels between the pillar and the
// background): a width from the silhouette does not depend on that depth.
bool silhouette(const Cloud& cluster, const Eigen::Vector2d& sensor, const Eigen::Vector2d& view,
                double slice_height_m, double fattening_rad, double* lo_t, double* hi_t)
{
  const Eigen::Vector2d side(-view.y(), view.x());
  std::map<long, std::vector<double>> slices;
  for (const auto& p : cluster)
  {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - sensor;
    const double along = d.dot(view);
    if (along > 0.1)
      slices[std::lround(std::floor(p.z / slice_height_m))].push_back(d.dot(side) / along);
  }
  double lo, hi;
  if (!sliceExtent(slices, &lo, &hi))
    return false;
  // The matcher's windows straddle a depth edge and give the background next to it the
  // foreground's disparity (foreground fattening): each edge is moved back by that angle.
  *lo_t = std::tan(std::atan(lo) + fattening_rad);
  *hi_t = std::tan(std::atan(hi) - fattening_rad);
  return *hi_t > *lo_t;
}

// At most 3000 of the cluster's points seen within `max_angle` of `ray` (from the sensor), every
// n-th, in the horizontal plane: the models' costs are evaluated thousands of times.
std::vector<Eigen::Vector2d> horizontalSample(
    const Cloud& cluster, const Eigen::Vector2d& sensor, const Eigen::Vector2d& ray,
    double max_angle = std::numeric_limits<double>::infinity())
{
  const Eigen::Vector2d ray_side(-ray.y(), ray.x());
  std::vector<Eigen::Vector2d> within;
  within.reserve(cluster.size());
  for (const auto& p : cluster)
  {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - sensor;
    if (std::abs(std::atan2(d.dot(ray_side), d.dot(ray))) <= max_angle)
      within.push_back(Eigen::Vector2d(p.x, p.y));
  }
  std::vector<Eigen::Vector2d> points;
  const std::size_t stride = 1 + within.size() / 3000;
  for (std::size_t i = 0; i < within.size(); i += stride)
    points.push_back(within[i]);
  return points;
}

// MSAC's cost of a model: the sum over the points of min(|distance to it|, truncation)^2.
template <typename Distance>
double msacCost(const std::vector<Eigen::Vector2d>& points, double truncation, Distance distance)
{
  double cost = 0.0;
  for (const auto& xy : points)
  {
    const double e = std::min(std::abs(distance(xy)), truncation);
    cost += e * e;
  }
  return cost;
}

// Round: PCL's cylinder model with normals (axis within axis_max_tilt_deg of vertical) gives the
// direction the pillar is seen in; the circle itself comes from the silhouette's two tangents and
// the distance of its middle (the points facing the sensor): r = D sin(h), D - r = the front's
// distance, h the half-angle the pillar subtends. The stereo noise at 7 m (5 cm along the rays)
// and the flying pixels at the edges pull a least-squares circle off by more than the issue's
// 5 cm; the silhouette does not depend on them.
std::optional<PillarFit> fitRound(const Cloud::Ptr& cluster, const Normals::Ptr& normals,
                                  const Eigen::Vector3d& sensor_M, const Tolerance& tolerance,
                                  const StructureDetector::Config& c)
{
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  seg.setModelType(pcl::SACMODEL_CYLINDER);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setNormalDistanceWeight(c.normal_distance_weight);
  seg.setMaxIterations(c.ransac_iterations);
  seg.setDistanceThreshold(tolerance.inlier_m);
  seg.setRadiusLimits(c.min_pillar_radius_m, c.max_pillar_radius_m);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(deg(c.axis_max_tilt_deg));
  seg.setOptimizeCoefficients(true);
  seg.setInputCloud(cluster);
  seg.setInputNormals(normals);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients model;
  seg.segment(inliers, model);

  const Eigen::Vector2d sensor(sensor_M.x(), sensor_M.y());
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : *cluster)
    centre += Eigen::Vector2d(p.x, p.y);
  centre /= static_cast<double>(cluster->size());
  if (model.values.size() == 7 && inliers.indices.size() >= 10)
    centre = Eigen::Vector2d(model.values[0], model.values[1]);
  const Eigen::Vector2d view = (centre - sensor).normalized();
  const Eigen::Vector2d side(-view.y(), view.x());
  double lo_t = 0.0, hi_t = 0.0;
  if (!view.allFinite() || !silhouette(*cluster, sensor, view, c.slice_height_m,
                                       c.silhouette_fattening_rad, &lo_t, &hi_t))
    return std::nullopt;
  const double alpha_lo = std::atan(lo_t), alpha_hi = std::atan(hi_t);
  const double beta = 0.5 * (alpha_lo + alpha_hi), h = 0.5 * (alpha_hi - alpha_lo);
  std::vector<double> front;
  for (const auto& p : *cluster)
  {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - sensor;
    if (std::abs(std::atan2(d.dot(side), d.dot(view)) - beta) <= h / 4.0)
      front.push_back(d.norm());
  }
  if (front.size() < 10 || !(h > 0.0 && h < kPi / 4.0))
    return std::nullopt;
  // The distance of the axis along the middle ray: of the circles tangent to both edges
  // (r = D sin h), the one that leaves the points the smallest MSAC cost, searched in 1 cm steps
  // then 2.5 mm, its front within half a radius of the front's median distance (the front's
  // depth alone is biased where the matcher smooths the curved face); the same search as the
  // square's, so that the two models compete on equal terms.
  const Eigen::Vector2d ray = std::cos(beta) * view + std::sin(beta) * side;
  // Every point: a round section's edges are grazing, and without them (the square's edge band)
  // 0 of 8 bench draws of the round pillar came within 5 cm instead of 6.
  const std::vector<Eigen::Vector2d> points = horizontalSample(*cluster, sensor, ray);
  const double front_m = median(front), sh = std::sin(h);
  double distance = front_m / (1.0 - sh), best_cost = 1e300;
  auto evaluate = [&](double d)
  {
    const Eigen::Vector2d at = sensor + d * ray;
    const double cost =
        msacCost(points, tolerance.inlier_m,
                 [&](const Eigen::Vector2d& xy) { return (xy - at).norm() - d * sh; });
    if (cost < best_cost)
    {
      best_cost = cost;
      distance = d;
    }
  };
  // D - r = front +- r / 2, r = D sin h.
  const double r_front = front_m * sh / (1.0 - sh);
  for (double d = (front_m - 0.5 * r_front) / (1.0 - sh);
       d <= (front_m + 0.5 * r_front) / (1.0 - sh); d += 0.01)
    evaluate(d);
  const double coarse = distance;
  for (double d = coarse - 0.01; d <= coarse + 0.01; d += 0.0025)
    evaluate(d);
  const double r = distance * sh;
  centre = sensor + distance * ray;
  if (!(r >= c.min_pillar_radius_m && r <= c.max_pillar_radius_m))
    return std::nullopt;

  std::vector<double> distances;
  distances.reserve(cluster->size());
  for (const auto& p : *cluster)
    distances.push_back(std::abs((Eigen::Vector2d(p.x, p.y) - centre).norm() - r));
  PillarFit fit;
  fit.shape = PillarShape::kRound;
  fit.axis_point_m = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  fit.radius_m = r;
  fit.side_m = 2.0 * r;
  fit.quality = qualityOf(distances, tolerance, c);
  return fit;
}

// Distance of a horizontal point to the outline of a square section (centre, unit face normal
// `a`, half side), negative inside.
double squareOutlineDistance(const Eigen::Vector2d& xy, const Eigen::Vector2d& centre,
                             const Eigen::Vector2d& a, double half_side)
{
  const Eigen::Vector2d d = xy - centre;
  const Eigen::Vector2d q(std::abs(d.dot(a)), std::abs(a.x() * d.y() - a.y() * d.x()));
  const Eigen::Vector2d outside = (q.array() - half_side).cwiseMax(0.0);
  return outside.squaredNorm() > 0.0 ? outside.norm() : std::max(q.x(), q.y()) - half_side;
}

// The cluster's silhouette from the sensor: its middle ray (horizontal, unit) and half-angle,
// searched about the cluster's mean direction; nullopt when it has no measurable width.
struct SilhouetteView
{
  Eigen::Vector2d ray;
  double half_angle;
};

std::optional<SilhouetteView> silhouetteView(const Cloud& cluster, const Eigen::Vector2d& sensor,
                                             const StructureDetector::Config& c)
{
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : cluster)
    mean += Eigen::Vector2d(p.x, p.y);
  mean /= static_cast<double>(cluster.size());
  const Eigen::Vector2d view0 = (mean - sensor).normalized();
  double lo_t = 0.0, hi_t = 0.0;
  if (!view0.allFinite() || !silhouette(cluster, sensor, view0, c.slice_height_m,
                                        c.silhouette_fattening_rad, &lo_t, &hi_t))
    return std::nullopt;
  const Eigen::Vector2d side0(-view0.y(), view0.x());
  const double alpha_lo = std::atan(lo_t), alpha_hi = std::atan(hi_t);
  const double beta = 0.5 * (alpha_lo + alpha_hi), h = 0.5 * (alpha_hi - alpha_lo);
  if (!(h > 0.0 && h < kPi / 4.0))
    return std::nullopt;
  return SilhouetteView{std::cos(beta) * view0 + std::sin(beta) * side0, h};
}

// The points inside the silhouette less its edge bands (Config::silhouette_edge_band_rad, at most
// a quarter of the half-angle each side): the matcher's depth there is pulled towards the sensor.
std::vector<Eigen::Vector2d> interiorSample(const Cloud& cluster, const Eigen::Vector2d& sensor,
                                            const SilhouetteView& view,
                                            const StructureDetector::Config& c)
{
  return horizontalSample(
      cluster, sensor, view.ray,
      view.half_angle - std::min(c.silhouette_edge_band_rad, 0.25 * view.half_angle));
}

// Square, from any side: the section's orientation and depth searched, its bearing and width
// taken from the silhouette. A centrally symmetric section seen from afar projects about its
// centre: the axis lies on the silhouette's middle ray (its image-space edges are right to a
// pixel, unlike the depth), at a distance D; for a yaw psi relative to that ray, D and the
// silhouette's half-angle give the side s (in perspective: halfSideFor). Of all
// (psi, D), the one whose outline leaves `interior` (interiorSample) the smallest MSAC cost wins:
// psi over 90 deg in 2 deg steps, then +-2 deg in 0.25 deg; D from the front's distance to
// 1.5 half-widths behind it in 1 cm steps. The faces' depth sets D; a yaw error of the faces
// (a stereo tilt of a few degrees) no longer moves the axis sideways.
std::optional<PillarFit> fitSquare(const Cloud::Ptr& cluster, const Eigen::Vector3d& sensor_M,
                                   const Tolerance& tolerance, const StructureDetector::Config& c)
{
  const Eigen::Vector2d sensor(sensor_M.x(), sensor_M.y());
  const auto view = silhouetteView(*cluster, sensor, c);
  if (!view)
    return std::nullopt;
  const Eigen::Vector2d ray = view->ray;
  const double h = view->half_angle;
  const std::vector<Eigen::Vector2d> interior = interiorSample(*cluster, sensor, *view, c);
  const Eigen::Vector2d ray_side(-ray.y(), ray.x());
  // The front: the points in the middle half of the silhouette.
  std::vector<double> front;
  for (const auto& p : *cluster)
  {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - sensor;
    if (std::abs(std::atan2(d.dot(ray_side), d.dot(ray))) <= h / 2.0)
      front.push_back(d.dot(ray));
  }
  if (front.size() < 10 || interior.empty())
    return std::nullopt;
  const double front_m = median(front);
  struct Pose
  {
    double psi = 0.0, distance = 0.0, half_side = 0.0, cost = 1e300;
  };
  // The half side whose silhouette, seen in perspective from the sensor, subtends h on each side
  // of the ray (the nearer corners bound it: wider than the orthographic s/2 (|cos| + |sin|)
  // by about s/(2D), 8 % at 7 m), by bisection: the subtended angle grows with the side. The
  // centre stays on the ray: a face seen off its normal projects about its front, not its
  // centre (1 cm across at 7 m for the left camera 13.5 cm beside the warehouse pillar's axis),
  // but placing it off the ray needs the face's yaw, which the stereo tilts by 2-3 deg: solved
  // exactly, the across error of the face-on draws spread over -1.2..+2.9 cm instead of
  // -2.2..-0.4.
  auto halfSideFor = [&](double psi, double distance)
  {
    const double cp = std::cos(psi), sp = std::sin(psi);
    auto subtended = [&](double half_side)
    {
      double lo = 1e9, hi = -1e9;
      for (const auto& [u, v] : {std::pair{1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {-1.0, -1.0}})
      {
        // The corner in (along the ray, across it): the face normal a = (-cp, sp).
        const double along = distance + half_side * (-cp * u - sp * v);
        const double across = half_side * (sp * u - cp * v);
        const double angle = std::atan2(across, along);
        lo = std::min(lo, angle);
        hi = std::max(hi, angle);
      }
      return 0.5 * (hi - lo);
    };
    double lo = 0.0, hi = distance * std::sin(h);  // orthographic face-on: the widest
    for (int i = 0; i < 30; ++i)
    {
      const double mid = 0.5 * (lo + hi);
      (subtended(mid) < h ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // The (psi, D) whose square leaves `sample` the smallest MSAC cost.
  const double half_width_front = front_m * std::tan(h);
  auto search = [&](const std::vector<Eigen::Vector2d>& sample)
  {
    Pose best;
    auto evaluate = [&](double psi, double distance)
    {
      // psi: a face normal's angle from the ray towards the sensor side.
      const double half_side = halfSideFor(psi, distance);
      const Eigen::Vector2d centre = sensor + distance * ray;
      const Eigen::Vector2d a = std::cos(psi) * (-ray) + std::sin(psi) * ray_side;
      const double cost = msacCost(sample, tolerance.inlier_m,
                                   [&](const Eigen::Vector2d& xy)
                                   { return squareOutlineDistance(xy, centre, a, half_side); });
      if (cost < best.cost)
        best = {psi, distance, half_side, cost};
    };
    for (double psi = -kPi / 4.0; psi < kPi / 4.0; psi += deg(2.0))
      for (double distance = front_m; distance <= front_m + 1.5 * half_width_front + 0.005;
           distance += 0.01)
        evaluate(psi, distance);
    const Pose coarse = best;
    for (double psi = coarse.psi - deg(2.0); psi <= coarse.psi + deg(2.0); psi += deg(0.25))
      for (double distance = coarse.distance - 0.02; distance <= coarse.distance + 0.02;
           distance += 0.0025)
        evaluate(psi, distance);
    return best;
  };
  // The cluster's distances to the square of `pose`.
  auto distancesTo = [&](const Pose& pose)
  {
    const Eigen::Vector2d centre = sensor + pose.distance * ray;
    const Eigen::Vector2d a = std::cos(pose.psi) * (-ray) + std::sin(pose.psi) * ray_side;
    std::vector<double> distances;
    distances.reserve(cluster->size());
    for (const auto& p : *cluster)
      distances.push_back(
          std::abs(squareOutlineDistance(Eigen::Vector2d(p.x, p.y), centre, a, pose.half_side)));
    return distances;
  };
  // Where the square is: from the interior. How well a square explains the cluster (the choice
  // against the circle, which is fitted on every point): the square best on every point, so that
  // the two models compete on the same points as before the edge bands (with the interior's
  // square instead, the circle won in 2 of 14 runs of cylinder_detector.test).
  const Pose best = search(interior);
  const Pose whole = search(horizontalSample(*cluster, sensor, ray));

  const double radius = std::sqrt(2.0) * best.half_side;
  if (!(radius >= c.min_pillar_radius_m && radius <= c.max_pillar_radius_m))
    return std::nullopt;
  const Eigen::Vector2d centre = sensor + best.distance * ray;
  const Eigen::Vector2d a = std::cos(best.psi) * (-ray) + std::sin(best.psi) * ray_side;
  PillarFit fit;
  fit.shape = PillarShape::kSquare;
  fit.axis_point_m = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  fit.radius_m = radius;
  fit.side_m = 2.0 * best.half_side;
  const double yaw = std::atan2(a.y(), a.x());
  fit.yaw_rad = yaw - kPi / 2.0 * std::floor((yaw + kPi / 4.0) / (kPi / 2.0));
  fit.quality = qualityOf(distancesTo(best), tolerance, c);
  fit.quality.truncated_mse_m2 = qualityOf(distancesTo(whole), tolerance, c).truncated_mse_m2;
  return fit;
}

// The better of the two fits of one cluster, by their MSAC costs on every point. The square has
// one more degree of freedom (its yaw: a square turned 45 deg follows a circle's front within a
// few centimetres), so it fits a round section nearly as well as the circle does, and better where
// the stereo flattens the curved front: it wins only when clearly better, below
// square_cost_ratio times the circle's cost (bench_detector's draws: square pillars at 0.48-0.78
// of it, the warehouse's face-on the closest at 0.75-0.78; the round one at 0.82-0.87, a clean
// thin one at 0.94-0.98). On the silhouette's interior alone the two cannot be told apart
// face-on: the round pillar came out at 0.72-0.77, the warehouse's square one at 0.68-0.76.
const PillarFit& better(const PillarFit& round, const PillarFit& square,
                        const StructureDetector::Config& c)
{
  return square.quality.truncated_mse_m2 < c.square_cost_ratio * round.quality.truncated_mse_m2
             ? square
             : round;
}

std::string describe(const PillarFit& fit)
{
  std::ostringstream out;
  out.precision(3);
  out << (fit.shape == PillarShape::kSquare ? "square" : "round") << " pillar at ("
      << fit.axis_point_m.x() << ", " << fit.axis_point_m.y() << "), radius " << fit.radius_m
      << " m, " << static_cast<int>(std::lround(100.0 * fit.quality.inlier_share))
      << " % inliers, RMS " << 100.0 * fit.quality.rms_residual_m << " cm"
      << (fit.quality.good ? "" : ": POOR FIT");
  return out.str();
}
}  // namespace

std::string validate(const StructureDetector::Config& c)
{
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(c.voxel_size_m))
    return "voxel_size_m must be > 0";
  if (!positive(c.max_range_m))
    return "max_range_m must be > 0";
  if (!positive(c.floor_distance_m))
    return "floor_distance_m must be > 0";
  if (!(c.floor_max_tilt_deg > 0.0 && c.floor_max_tilt_deg < 45.0))
    return "floor_max_tilt_deg must be in (0, 45)";
  if (!std::isfinite(c.floor_prior_z_m))
    return "floor_prior_z_m must be finite";
  if (!positive(c.floor_search_band_m))
    return "floor_search_band_m must be > 0";
  if (!(c.floor_clearance_m >= 0.0))
    return "floor_clearance_m must be >= 0";
  if (!positive(c.cluster_tolerance_m))
    return "cluster_tolerance_m must be > 0";
  if (c.min_cluster_points < 10)
    return "min_cluster_points must be >= 10";
  if (!positive(c.min_pillar_height_m))
    return "min_pillar_height_m must be > 0";
  if (!positive(c.min_pillar_radius_m) || !(c.max_pillar_radius_m > c.min_pillar_radius_m))
    return "min_pillar_radius_m and max_pillar_radius_m must satisfy 0 < min < max";
  if (!(c.max_pillar_width_m >= 2.0 * c.min_pillar_radius_m))
    return "max_pillar_width_m must be >= 2 min_pillar_radius_m";
  if (!(c.max_bearing_deg > 0.0 && c.max_bearing_deg <= 90.0))
    return "max_bearing_deg must be in (0, 90]";
  if (!positive(c.normal_radius_m))
    return "normal_radius_m must be > 0";
  if (!(c.axis_max_tilt_deg > 0.0 && c.axis_max_tilt_deg < 45.0))
    return "axis_max_tilt_deg must be in (0, 45)";
  if (!(c.normal_distance_weight >= 0.0 && c.normal_distance_weight <= 1.0))
    return "normal_distance_weight must be in [0, 1]";
  if (c.ransac_iterations < 1)
    return "ransac_iterations must be >= 1";
  if (!(c.square_cost_ratio > 0.0 && c.square_cost_ratio <= 1.0))
    return "square_cost_ratio must be in (0, 1]";
  if (!positive(c.slice_height_m))
    return "slice_height_m must be > 0";
  if (!(c.silhouette_fattening_rad >= 0.0 && c.silhouette_fattening_rad < 0.1))
    return "silhouette_fattening_rad must be in [0, 0.1)";
  if (!(c.silhouette_edge_band_rad >= 0.0 && c.silhouette_edge_band_rad < 0.2))
    return "silhouette_edge_band_rad must be in [0, 0.2)";
  if (!(std::isfinite(c.depth_noise_at_1m_m) && c.depth_noise_at_1m_m >= 0.0))
    return "depth_noise_at_1m_m must be >= 0";
  if (!positive(c.inlier_distance_m))
    return "inlier_distance_m must be > 0";
  if (!positive(c.inlier_noise_sigmas) || !positive(c.max_rms_noise_sigmas))
    return "inlier_noise_sigmas and max_rms_noise_sigmas must be > 0";
  if (!(c.min_inlier_share >= 0.0 && c.min_inlier_share <= 1.0))
    return "min_inlier_share must be in [0, 1]";
  if (!positive(c.max_rms_residual_m))
    return "max_rms_residual_m must be > 0";
  if (!positive(c.facade_distance_m))
    return "facade_distance_m must be > 0";
  if (!positive(c.min_facade_width_m) || !positive(c.min_facade_height_m))
    return "min_facade_width_m and min_facade_height_m must be > 0";
  if (!(c.max_facade_angle_deg > 0.0 && c.max_facade_angle_deg <= 90.0))
    return "max_facade_angle_deg must be in (0, 90]";
  if (!(c.facade_relief_m >= 0.0 && c.facade_relief_m <= 1.0))
    return "facade_relief_m must be in [0, 1]";
  if (c.facade_max_points < 1000)
    return "facade_max_points must be >= 1000";
  if (!positive(c.facade_layer_search_m))
    return "facade_layer_search_m must be > 0";
  if (!(c.facade_front_layer_share > 0.0 && c.facade_front_layer_share <= 1.0))
    return "facade_front_layer_share must be in (0, 1]";
  return "";
}

StructureDetector::StructureDetector(const Config& config) : config_(config)
{
  const std::string error = validate(config_);
  if (!error.empty())
    throw std::invalid_argument("StructureDetector::Config: " + error);
}

DetectionResult StructureDetector::detectPillar(const pcl::PointCloud<pcl::PointXYZ>& cloud_M,
                                                const Eigen::Vector3d& sensor_M,
                                                const Eigen::Vector3d& forward_M) const
{
  const Config& c = config_;
  Prepared prepared = prepare(cloud_M, sensor_M, c);
  DetectionResult result = resultOf(prepared);
  if (!prepared.floor_found)
  {
    if (!c.floor_fallback_to_prior || prepared.structure->empty())
    {
      result.summary = "no pillar: no floor in view (" + std::to_string(result.input_points) +
                       " points) to stand it on";
      return result;
    }
    // Landed, the MAV stands on the take-off floor: seen at grazing angles from 9 cm up, the
    // floor may give too few points to fit (a view across a corner of the hall), but its height
    // is known. The points up to the clearance above it go, as they would above a fitted floor.
    Cloud::Ptr above(new Cloud);
    for (const auto& p : *prepared.structure)
    {
      if (p.z > c.floor_prior_z_m + c.floor_clearance_m)
        above->push_back(p);
    }
    prepared.structure = above;
    prepared.floor_z_m = c.floor_prior_z_m;
    result.floor_assumed = true;
    result.floor_z_m = c.floor_prior_z_m;
    result.structure_points = above->size();
  }
  const auto clusters = clustersOf(prepared.structure, c.cluster_tolerance_m, c.min_cluster_points);
  result.clusters = clusters.size();
  const Eigen::Vector2d forward = horizontalUnit(forward_M);
  const Eigen::Vector2d sensor(sensor_M.x(), sensor_M.y());
  auto bearingOf = [&](const Eigen::Vector2d& point)
  {
    const Eigen::Vector2d to = point - sensor;
    return std::atan2(forward.x() * to.y() - forward.y() * to.x(), forward.dot(to));
  };

  // Tall, narrow clusters in front, the most faced first.
  struct Candidate
  {
    Cloud::Ptr cloud;
    double bearing_rad;
    double distance_m;
    double top_z_m;
  };
  std::vector<Candidate> candidates;
  for (const auto& indices : clusters)
  {
    Cloud::Ptr cluster(new Cloud);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<double> xs, ys, zs;
    for (int i : indices.indices)
    {
      const auto& p = (*prepared.structure)[i];
      cluster->push_back(p);
      sum += p.getVector3fMap().cast<double>();
      xs.push_back(p.x);
      ys.push_back(p.y);
      zs.push_back(p.z);
    }
    // Extents without the 2 % farthest out each way: the flying pixels along a pillar's edges
    // reach a metre towards the camera, more of them the more clouds are accumulated.
    const double top_z = quantile(zs, 0.98);
    if (top_z - prepared.floor_z_m < c.min_pillar_height_m)
      continue;
    if (std::max(quantile(xs, 0.98) - quantile(xs, 0.02), quantile(ys, 0.98) - quantile(ys, 0.02)) >
        c.max_pillar_width_m)
      continue;
    const Eigen::Vector3d mean = sum / static_cast<double>(cluster->size());
    const double bearing = bearingOf(mean.head<2>());
    if (std::abs(bearing) > deg(c.max_bearing_deg))
      continue;
    candidates.push_back({cluster, bearing, (mean.head<2>() - sensor).norm(), top_z});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& x, const Candidate& y)
            { return std::abs(x.bearing_rad) < std::abs(y.bearing_rad); });

  for (const Candidate& candidate : candidates)
  {
    const Tolerance tolerance = toleranceAt(candidate.distance_m, c);
    const Normals::Ptr normals = normalsOf(candidate.cloud, sensor_M, c.normal_radius_m);
    const auto square = fitSquare(candidate.cloud, sensor_M, tolerance, c);
    const auto round = fitRound(candidate.cloud, normals, sensor_M, tolerance, c);
    if (!round && !square)
      continue;
    PillarFit fit = round && square ? better(*round, *square, c) : round ? *round : *square;
    fit.axis_point_m.z() = prepared.floor_z_m;
    fit.height_m = candidate.top_z_m - prepared.floor_z_m;
    fit.bearing_rad = bearingOf(fit.axis_point_m.head<2>());
    result.pillar = fit;
    result.summary = describe(fit);
    if (result.floor_assumed)
      result.summary += " (floor not seen: the take-off floor assumed)";
    return result;
  }
  std::ostringstream out;
  out << "no pillar: " << clusters.size() << " objects on the floor, none at least "
      << c.min_pillar_height_m << " m tall, at most " << c.max_pillar_width_m
      << " m wide and within " << c.max_bearing_deg << " deg of the heading";
  if (!candidates.empty())
    out << " that fits a round or square section";
  if (result.floor_assumed)
    out << " (floor not seen: the take-off floor assumed)";
  result.summary = out.str();
  return result;
}

// The facade is the face nearest the sensor: what the MAV would meet first. A structure made
// of layers (a mezzanine's edge with the racks and goods a metre behind it) gives one vertical
// plane to RANSAC at the coarse tolerance of the range, placed between the layers. The front
// layer of the points' distances from the sensor along the fitted normal (front_layer.h,
// smoothed over three equal bins: band_m wide) and the median of its points give the plane's
// offset (along n).
double frontLayerOffset(const Cloud& points, const Eigen::Vector2d& n,
                        const Eigen::Vector2d& towards, const Eigen::Vector2d& sensor,
                        double band_m, double min_share)
{
  const double sensor_offset = sensor.dot(n);
  const double sign = towards.dot(n) >= 0.0 ? 1.0 : -1.0;  // range = sign * (sensor_offset - p.n)
  std::vector<double> ranges;
  ranges.reserve(points.size());
  for (const auto& p : points)
    ranges.push_back(sign * (sensor_offset - Eigen::Vector2d(p.x, p.y).dot(n)));
  const double lo = *std::min_element(ranges.begin(), ranges.end());
  const double hi = *std::max_element(ranges.begin(), ranges.end());
  // Smoothed over three equal bins: a layer's noise spreads it over band_m.
  const FrontLayer front = frontLayer(ranges, lo, hi, band_m, min_share, 1.0);
  std::vector<double> layer;
  layer.reserve(front.members.size());
  for (std::size_t i : front.members)
    layer.push_back(Eigen::Vector2d(points[i].x, points[i].y).dot(n));
  return layer.empty() ? sensor_offset - sign * front.centre : median(layer);
}

DetectionResult StructureDetector::detectFacade(const pcl::PointCloud<pcl::PointXYZ>& cloud_M,
                                                const Eigen::Vector3d& sensor_M,
                                                const Eigen::Vector3d& forward_M) const
{
  const Config& c = config_;
  const Prepared prepared = prepare(cloud_M, sensor_M, c);
  DetectionResult result = resultOf(prepared);
  const Eigen::Vector2d backward = -horizontalUnit(forward_M);

  // Vertical planes, the largest first; up to three are tried (a side wall or a rack in front
  // may be larger than the facade faced).
  // The plane's tolerances at the typical range of what is in view.
  std::vector<double> ranges;
  ranges.reserve(prepared.structure->size());
  for (const auto& p : *prepared.structure)
    ranges.push_back((p.getVector3fMap().cast<double>() - sensor_M).norm());
  const Tolerance tolerance = toleranceAt(ranges.empty() ? 0.0 : median(ranges), c);
  const double plane_threshold_m = std::max(c.facade_distance_m, tolerance.inlier_m);

  // Without a floor found (a facade filling the view hides it), the take-off floor's prior
  // bounds the structure from below: the false matches of the near floor lie under it.
  // A facade fills the view: every n-th point (at most facade_max_points) keeps RANSAC and the
  // clustering cheap, and the layers' proportions.
  Cloud::Ptr structure(new Cloud);
  const double keep_above = prepared.floor_found ? -1e300 : c.floor_prior_z_m + c.floor_clearance_m;
  const std::size_t stride =
      1 + prepared.structure->size() / static_cast<std::size_t>(c.facade_max_points);
  for (std::size_t i = 0; i < prepared.structure->size(); i += stride)
  {
    const auto& p = (*prepared.structure)[i];
    if (p.z > keep_above)
      structure->push_back(p);
  }
  Cloud::Ptr remaining(new Cloud(*structure));
  std::optional<FacadeFit> best;
  for (int attempt = 0; attempt < 3 && remaining->size() >= 3; ++attempt)
  {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_PARALLEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setAxis(Eigen::Vector3f::UnitZ());
    seg.setEpsAngle(deg(c.axis_max_tilt_deg));
    seg.setDistanceThreshold(plane_threshold_m);
    seg.setMaxIterations(c.ransac_iterations);
    seg.setOptimizeCoefficients(true);
    seg.setInputCloud(remaining);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients model;
    seg.segment(inliers, model);
    if (model.values.size() != 4 ||
        inliers.indices.size() < static_cast<std::size_t>(c.min_cluster_points))
      break;

    Cloud::Ptr ransac_points(new Cloud);
    Cloud::Ptr rest(new Cloud);
    std::vector<bool> is_inlier(remaining->size(), false);
    for (int i : inliers.indices)
      is_inlier[i] = true;
    for (std::size_t i = 0; i < remaining->size(); ++i)
      (is_inlier[i] ? ransac_points : rest)->push_back((*remaining)[i]);
    remaining = rest;

    Eigen::Vector2d n(model.values[0], model.values[1]);
    if (n.norm() < 1e-6)
      continue;
    n.normalize();
    // The front layer: of the structure within 1.5 m of the RANSAC plane, along its normal.
    std::vector<double> ransac_depth;
    for (const auto& p : *ransac_points)
      ransac_depth.push_back(Eigen::Vector2d(p.x, p.y).dot(n));
    const double ransac_offset = median(ransac_depth);
    const Eigen::Vector2d sensor_xy(sensor_M.x(), sensor_M.y());
    const Eigen::Vector2d towards_sensor =
        sensor_xy.dot(n) - ransac_offset >= 0.0 ? n : Eigen::Vector2d(-n);
    Cloud near_plane;
    for (const auto& p : *structure)
    {
      if (std::abs(Eigen::Vector2d(p.x, p.y).dot(n) - ransac_offset) <= c.facade_layer_search_m)
        near_plane.push_back(p);
    }
    if (near_plane.empty())
      continue;
    const double front_offset = frontLayerOffset(near_plane, n, towards_sensor, sensor_xy,
                                                 plane_threshold_m, c.facade_front_layer_share);
    Cloud::Ptr plane_points(new Cloud);
    for (const auto& p : near_plane)
    {
      if (std::abs(Eigen::Vector2d(p.x, p.y).dot(n) - front_offset) <= plane_threshold_m)
        plane_points->push_back(p);
    }
    // The plane's largest connected piece: coplanar objects elsewhere are not the facade.
    const auto pieces = clustersOf(plane_points, 2.0 * c.cluster_tolerance_m, c.min_cluster_points);
    if (pieces.empty())
      continue;
    const auto& piece = *std::max_element(pieces.begin(), pieces.end(),
                                          [](const pcl::PointIndices& x, const pcl::PointIndices& y)
                                          { return x.indices.size() < y.indices.size(); });
    std::vector<double> along, up;
    const Eigen::Vector2d u1(-n.y(), n.x());
    for (int i : piece.indices)
    {
      const auto& p = (*plane_points)[i];
      along.push_back(Eigen::Vector2d(p.x, p.y).dot(u1));
      up.push_back(p.z);
    }
    const double offset = front_offset;
    const double sensor_side = Eigen::Vector2d(sensor_M.x(), sensor_M.y()).dot(n) - offset;
    FacadeFit fit;
    const Eigen::Vector2d towards = sensor_side >= 0.0 ? n : Eigen::Vector2d(-n);
    if (std::acos(std::clamp(towards.dot(backward), -1.0, 1.0)) > deg(c.max_facade_angle_deg))
      continue;
    const double a_lo = quantile(along, 0.01), a_hi = quantile(along, 0.99);
    const double z_lo = quantile(up, 0.01), z_hi = quantile(up, 0.99);
    fit.width_m = a_hi - a_lo;
    fit.height_m = z_hi - z_lo;
    if (fit.width_m < c.min_facade_width_m || fit.height_m < c.min_facade_height_m)
      continue;
    fit.normal = Eigen::Vector3d(towards.x(), towards.y(), 0.0);
    fit.u1 = Eigen::Vector3d::UnitZ().cross(fit.normal);  // u1 x z = normal
    const Eigen::Vector2d mid = offset * n + 0.5 * (a_lo + a_hi) * u1;
    fit.centre_m = Eigen::Vector3d(mid.x(), mid.y(), 0.5 * (z_lo + z_hi));
    fit.distance_m = std::abs(sensor_side);

    // Quality: every structure point in front of or behind the fitted rectangle, within 0.3 m.
    std::vector<double> distances;
    for (const auto& p : *structure)
    {
      const Eigen::Vector2d xy(p.x, p.y);
      const double s = xy.dot(u1);
      const double d = std::abs(xy.dot(n) - offset);
      if (s >= a_lo && s <= a_hi && p.z >= z_lo && p.z <= z_hi && d <= 0.3)
        distances.push_back(d);
    }
    // A facade's relief (a beam before its columns) adds to the noise the residuals may show.
    const Tolerance with_relief{tolerance.inlier_m,
                                std::hypot(tolerance.max_rms_m, c.facade_relief_m)};
    fit.quality = qualityOf(distances, with_relief, c);
    // The nearest of the facades found: the face the MAV would meet first.
    if (!best || fit.distance_m < best->distance_m)
      best = fit;
  }
  result.facade = best;
  std::ostringstream out;
  out.precision(3);
  if (best)
  {
    out << "facade " << best->distance_m << " m ahead, " << best->width_m << " m x "
        << best->height_m << " m, "
        << static_cast<int>(std::lround(100.0 * best->quality.inlier_share)) << " % inliers, RMS "
        << 100.0 * best->quality.rms_residual_m << " cm"
        << (best->quality.good ? "" : ": POOR FIT");
  }
  else
  {
    out << "no facade: no vertical plane at least " << c.min_facade_width_m << " m x "
        << c.min_facade_height_m << " m facing the sensor in " << result.structure_points
        << " points";
  }
  result.summary = out.str();
  return result;
}

}  // namespace detection
}  // namespace surface_teleop
