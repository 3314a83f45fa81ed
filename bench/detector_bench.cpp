// The pillar detector's accuracy and steadiness on what the on-board camera sees (issue 9: axis
// and radius within 5 cm, no candidate without a pillar): for each scene and ground pose, N
// independent detections (fresh camera noise for each, 4 pairs accumulated as the node does),
// and for each the axis error split along the view and across it, the radius error, the shape,
// the verdict and the CPU time. Beside ours, on the same clouds, the textbook PCL pipeline the
// issue names: crop and down-sample, the floor cut at its true height, Euclidean clusters, the
// faced tall cluster, SACSegmentationFromNormals with SACMODEL_CYLINDER, axis vertical.
//   bench_detector [--trials N] [--frames N] [--case NAME] [--verbose]
#include "../test/unit/detection_rendered_view.h"
#include "surface_teleop/detection/structure_detector.h"
#include "thread_cpu_time.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

using namespace surface_teleop;
using namespace surface_teleop::detection;

namespace
{
using surface_teleop::bench::threadCpuMs;

constexpr double kPi = 3.14159265358979323846;

struct Case
{
  std::string name;
  std::string scene;  // relative to the source tree
  Eigen::Vector3d base_M;
  double yaw_rad;
  bool has_pillar;
  PillarShape shape;
  Eigen::Vector2d axis;
  double radius_m;  // circumscribed for a square section
};

std::vector<Case> cases()
{
  const std::string scenes = "test/data/scenes/";
  const Eigen::Vector3d ground(-7.0, 0.0, 0.148);  // config/scenarios/cylinder.yaml
  const double r_square = std::sqrt(0.5);
  // From (-5, -5) facing the origin: the warehouse pillar's corner, two faces at 45 deg.
  const Eigen::Vector3d diagonal(-5.0, -5.0, 0.148);
  // 6 m away facing +x, the pillar 10 deg to the right of the heading.
  const Eigen::Vector3d aside(-5.91, 1.04, 0.148);
  const Eigen::Vector2d origin(0.0, 0.0);
  const std::string warehouse = "config/scenes/warehouse.yaml";
  const PillarShape square = PillarShape::kSquare, round = PillarShape::kRound;
  // One case per line.
  // clang-format off
  return {
      {"warehouse", warehouse, ground, 0.0, true, square, origin, r_square},
      {"warehouse_diagonal", warehouse, diagonal, kPi / 4.0, true, square, origin, r_square},
      {"warehouse_aside", warehouse, aside, 0.0, true, square, origin, r_square},
      {"clutter", scenes + "clutter.yaml", ground, 0.0, true, square, origin, r_square},
      {"round", scenes + "round_pillar.yaml", ground, 0.0, true, round, origin, 0.4},
      {"thin", scenes + "thin_pillar.yaml", ground, 0.0, true, round, origin, 0.15},
      {"two_pillars", scenes + "two_pillars.yaml", ground, 0.0, true, square, origin,
       0.8 * r_square},
      {"no_pillar", scenes + "no_pillar.yaml", ground, 0.0, false, round, origin, 0.0},
  };
  // clang-format on
}

double quantileOf(std::vector<double> v, double q)
{
  if (v.empty())
    return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

// One detection's outcome against the scene's truth.
struct Outcome
{
  bool found = false;
  bool good = false;
  bool shape_ok = false;
  double axis_error_m = 0.0;
  double along_m = 0.0;   // along the view from the sensor (positive: too deep)
  double across_m = 0.0;  // across it (positive: to the sensor's left)
  double radius_error_m = 0.0;
  double cpu_ms = 0.0;
};

Outcome judge(const Case& c, const RenderedView& view, bool found, bool good, PillarShape shape,
              const Eigen::Vector2d& axis, double radius_m, double cpu_ms)
{
  Outcome o;
  o.found = found;
  o.cpu_ms = cpu_ms;
  if (!found || !c.has_pillar)
    return o;
  o.good = good;
  o.shape_ok = shape == c.shape;
  const Eigen::Vector2d view_dir = (c.axis - view.sensor_M.head<2>()).normalized();
  const Eigen::Vector2d left(-view_dir.y(), view_dir.x());
  const Eigen::Vector2d e = axis - c.axis;
  o.axis_error_m = e.norm();
  o.along_m = e.dot(view_dir);
  o.across_m = e.dot(left);
  o.radius_error_m = radius_m - c.radius_m;
  return o;
}

// The textbook pipeline of the issue, on the same cloud: what PCL gives without our models.
struct PeerFit
{
  bool found = false;
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

PeerFit pclCylinder(const RenderedView& view, const StructureDetector::Config& c)
{
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr cropped(new Cloud);
  for (const auto& p : view.cloud_M)
  {
    // The floor at its true height (z = 0) plus the same clearance: an advantage over ours,
    // which has to find it.
    if (std::isfinite(p.x) && p.z > c.floor_clearance_m &&
        (p.getVector3fMap().cast<double>() - view.sensor_M).norm() <= c.max_range_m)
      cropped->push_back(p);
  }
  Cloud::Ptr sampled(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cropped);
  const auto leaf = static_cast<float>(c.voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*sampled);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(sampled);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(c.cluster_tolerance_m);
  extraction.setMinClusterSize(c.min_cluster_points);
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(sampled);
  std::vector<pcl::PointIndices> clusters;
  extraction.extract(clusters);
  const Eigen::Vector2d forward = view.forward_M.head<2>().normalized();
  const Eigen::Vector2d sensor = view.sensor_M.head<2>();
  Cloud::Ptr best;
  double best_bearing = c.max_bearing_deg * kPi / 180.0;
  for (const auto& indices : clusters)
  {
    Cloud::Ptr cluster(new Cloud);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    float top = -1e9f;
    for (int i : indices.indices)
    {
      cluster->push_back((*sampled)[i]);
      mean += Eigen::Vector2d((*sampled)[i].x, (*sampled)[i].y);
      top = std::max(top, (*sampled)[i].z);
    }
    mean /= static_cast<double>(cluster->size());
    const Eigen::Vector2d to = mean - sensor;
    const double bearing =
        std::abs(std::atan2(forward.x() * to.y() - forward.y() * to.x(), forward.dot(to)));
    if (top >= c.min_pillar_height_m && bearing < best_bearing)
    {
      best = cluster;
      best_bearing = bearing;
    }
  }
  PeerFit fit;
  if (!best)
    return fit;
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setRadiusSearch(c.normal_radius_m);
  estimation.setInputCloud(best);
  estimation.compute(*normals);
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  seg.setModelType(pcl::SACMODEL_CYLINDER);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setNormalDistanceWeight(c.normal_distance_weight);
  seg.setMaxIterations(c.ransac_iterations);
  seg.setDistanceThreshold(0.05);
  seg.setRadiusLimits(c.min_pillar_radius_m, c.max_pillar_radius_m);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(c.axis_max_tilt_deg * kPi / 180.0);
  seg.setOptimizeCoefficients(true);
  seg.setInputCloud(best);
  seg.setInputNormals(normals);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients model;
  seg.segment(inliers, model);
  if (model.values.size() != 7 || inliers.indices.size() < 10)
    return fit;
  // The axis point where the (near-vertical) axis meets the floor.
  const Eigen::Vector3d p(model.values[0], model.values[1], model.values[2]);
  const Eigen::Vector3d d(model.values[3], model.values[4], model.values[5]);
  const Eigen::Vector3d at_floor =
      std::abs(d.z()) > 1e-6 ? Eigen::Vector3d(p - p.z() / d.z() * d) : p;
  fit.found = true;
  fit.axis = at_floor.head<2>();
  fit.radius_m = model.values[6];
  return fit;
}

void printRow(const char* who, const Case& c, const std::vector<Outcome>& outcomes)
{
  int found = 0, good = 0, shape_ok = 0, within = 0;
  std::vector<double> axis, along, across, radius, cpu;
  for (const Outcome& o : outcomes)
  {
    cpu.push_back(o.cpu_ms);
    if (!o.found)
      continue;
    ++found;
    good += o.good ? 1 : 0;
    if (!c.has_pillar)
      continue;
    shape_ok += o.shape_ok ? 1 : 0;
    within += o.axis_error_m <= 0.05 && std::abs(o.radius_error_m) <= 0.05 ? 1 : 0;
    axis.push_back(100.0 * o.axis_error_m);
    along.push_back(100.0 * o.along_m);
    across.push_back(100.0 * o.across_m);
    radius.push_back(100.0 * std::abs(o.radius_error_m));
  }
  const int n = static_cast<int>(outcomes.size());
  if (!c.has_pillar)
  {
    std::printf("  %-5s %-19s candidates %d of %d (expected 0)  cpu median %.0f ms\n", who,
                c.name.c_str(), found, n, quantileOf(cpu, 0.5));
    return;
  }
  std::printf(
      "  %-5s %-19s found %2d/%d good %2d shape %2d within 5 cm %2d | axis cm med %5.1f "
      "p90 %5.1f max %5.1f | along %+5.1f..%+5.1f across %+5.1f..%+5.1f | radius cm med "
      "%4.1f max %4.1f | cpu %4.0f ms\n",
      who, c.name.c_str(), found, n, good, shape_ok, within, quantileOf(axis, 0.5),
      quantileOf(axis, 0.9), quantileOf(axis, 1.0), quantileOf(along, 0.0), quantileOf(along, 1.0),
      quantileOf(across, 0.0), quantileOf(across, 1.0), quantileOf(radius, 0.5),
      quantileOf(radius, 1.0), quantileOf(cpu, 0.5));
}

[[noreturn]] void usage(const std::string& error)
{
  std::fprintf(stderr,
               "bench_detector: %s\nusage: bench_detector [--trials N] [--frames N] "
               "[--case NAME] [--verbose]\n",
               error.c_str());
  std::exit(2);
}
}  // namespace

int main(int argc, char** argv)
{
  int trials = 8, frames = 4;
  std::string only;
  bool verbose = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string
    {
      if (i + 1 >= argc)
        usage(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--trials")
      trials = std::atoi(value().c_str());
    else if (arg == "--frames")
      frames = std::atoi(value().c_str());
    else if (arg == "--case")
      only = value();
    else if (arg == "--verbose")
      verbose = true;
    else
      usage("unknown argument '" + arg + "'");
  }
  if (trials < 1 || frames < 1)
    usage("--trials and --frames must be >= 1");

  const std::string source = SURFACE_TELEOP_SOURCE_DIR;
  const StructureDetector detector;
  std::printf(
      "bench detector: %d detections per case, %d pairs each (fresh camera noise), "
      "one core; errors against the scene's truth\n",
      trials, frames);
  bool any = false;
  for (const Case& c : cases())
  {
    if (!only.empty() && c.name != only)
      continue;
    any = true;
    std::vector<Outcome> ours, peer;
    for (int t = 0; t < trials; ++t)
    {
      const RenderedView view = renderView(source + "/" + c.scene, frames, c.base_M, c.yaw_rad,
                                           "cylinder", 1000u + static_cast<std::uint64_t>(t));
      double t0 = threadCpuMs();
      const DetectionResult result =
          detector.detectPillar(view.cloud_M, view.sensor_M, view.forward_M);
      const double ours_ms = threadCpuMs() - t0;
      const bool found = result.pillar.has_value();
      ours.push_back(judge(
          c, view, found, found && result.pillar->quality.good,
          found ? result.pillar->shape : PillarShape::kRound,
          found ? Eigen::Vector2d(result.pillar->axis_point_m.head<2>()) : Eigen::Vector2d::Zero(),
          found ? result.pillar->radius_m : 0.0, ours_ms));
      t0 = threadCpuMs();
      const PeerFit p = pclCylinder(view, detector.config());
      const double peer_ms = threadCpuMs() - t0;
      peer.push_back(
          judge(c, view, p.found, p.found, PillarShape::kRound, p.axis, p.radius_m, peer_ms));
      if (verbose)
      {
        const Outcome& o = ours.back();
        std::printf(
            "    %s trial %d: %s | axis %.1f cm (along %+.1f, across %+.1f), radius %+.1f "
            "cm\n",
            c.name.c_str(), t, result.summary.c_str(), 100.0 * o.axis_error_m, 100.0 * o.along_m,
            100.0 * o.across_m, 100.0 * o.radius_error_m);
      }
    }
    printRow("ours", c, ours);
    printRow("pcl", c, peer);
    std::fflush(stdout);
  }
  if (!any)
    usage("no case named '" + only + "'");
  return 0;
}
