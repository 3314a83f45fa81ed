// map_accuracy: the flight report's map figures. A mesh saved by tsdf_mapper's ~save_map
// against the simulated scene's true geometry (mapping_evaluation): the vertices' RMS distance
// to the nearest true surface, and the share of the inspected structure's surface the camera saw
// along the flown trajectory that has a vertex within 5 cm; and the structure's true axis and
// radius, for the detector's error; and the flight's clearance: the least signed distance of
// base_link along the trajectory to the scene's faces that reach above --clearance-min-height
// (the floor and its markings do not; negative: inside a solid).
// No ROS: run by scripts/flight_report.py.
//
//   map_accuracy --scene FILE --origin NAME [--trajectory truth.tum [--ply FILE]]
//                [--structure pillar] [--max-depth 6.0] [--view-period 1.0]
//                [--clearance-period 0.05] [--clearance-min-height 0.02]
//                [--clearance-margin 0.3]
//
// Without --trajectory only the structure's truth; without --ply no map figures. Prints one JSON
// object on stdout; exits 1 with a message on stderr on bad input.
#include "surface_teleop/mapping/map_export.h"
#include "surface_teleop/mapping/mapping_evaluation.h"
#include "surface_teleop/sim/stereo_renderer.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
using namespace surface_teleop;

// base_link poses of a TUM file (t x y z qx qy qz qw), one every period_s at most. A partial
// last line (the recorder still writing) is skipped; any other malformed line is an error.
std::vector<Eigen::Isometry3d> readTum(const std::string& path, double period_s,
                                       std::vector<double>* stamps_s = nullptr)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path);
  std::vector<Eigen::Isometry3d> poses;
  double last_t = -INFINITY;
  std::string line;
  int number = 0;
  int malformed = 0;
  while (std::getline(in, line))
  {
    ++number;
    if (malformed)
      throw std::runtime_error(path + ":" + std::to_string(malformed) + ": not a TUM pose line");
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream fields(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(fields >> t >> x >> y >> z >> qx >> qy >> qz >> qw))
    {
      malformed = number;
      continue;
    }
    if (t - last_t < period_s)
      continue;
    last_t = t;
    if (stamps_s)
      stamps_s->push_back(t);
    Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
    T_M_B.translation() = Eigen::Vector3d(x, y, z);
    T_M_B.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    poses.push_back(T_M_B);
  }
  if (poses.empty())
    throw std::runtime_error(path + " holds no pose");
  return poses;
}

int run(int argc, char** argv)
{
  std::map<std::string, std::string> args = {
      {"--structure", "pillar"},          {"--max-depth", "6.0"},
      {"--view-period", "1.0"},           {"--clearance-period", "0.05"},
      {"--clearance-min-height", "0.02"}, {"--clearance-margin", "0.3"}};
  if ((argc - 1) % 2 != 0)
    throw std::runtime_error("arguments come in --name value pairs (see the file's header)");
  for (int i = 1; i + 1 < argc; i += 2)
    args[argv[i]] = argv[i + 1];
  for (const char* required : {"--scene", "--origin"})
    if (!args.count(required))
      throw std::runtime_error(std::string("missing ") + required + " (see the file's header)");
  if (args.count("--ply") && !args.count("--trajectory"))
    throw std::runtime_error("--ply needs --trajectory (the views of the coverage)");
  const double max_depth_m = std::stod(args["--max-depth"]);
  const double period_s = std::stod(args["--view-period"]);
  const double clearance_period_s = std::stod(args["--clearance-period"]);
  const double clearance_margin_m = std::stod(args["--clearance-margin"]);
  if (!(max_depth_m > 0.0) || !(period_s > 0.0) || !(clearance_period_s > 0.0) ||
      !(clearance_margin_m >= 0.0))
    throw std::runtime_error(
        "--max-depth, --view-period and --clearance-period must be > 0, --clearance-margin >= 0");

  auto scene =
      std::make_shared<const sim::Scene>(sim::loadScene(args["--scene"], args["--origin"]));
  std::printf("{\n  \"structure\": \"%s\"", args["--structure"].c_str());
  if (args.count("--ply"))
  {
    std::vector<Eigen::Vector3f> vertices;
    std::string why;
    if (!mapping::readPlyVertices(args["--ply"], &vertices, &why))
      throw std::runtime_error(why);
    const Eigen::Isometry3d T_B_L = sim::StereoRig().leftInBase();
    std::vector<Eigen::Isometry3d> cameras;
    for (const Eigen::Isometry3d& T_M_B : readTum(args["--trajectory"], period_s))
      cameras.push_back(T_M_B * T_B_L);
    const std::vector<mapping::MappingFrame> views = mapping::trueDepthViews(scene, cameras);
    const mapping::MeshAccuracy a =
        mapping::evaluateVertices(vertices, *scene, views, args["--structure"], max_depth_m);
    std::printf(",\n  \"vertices\": %zu,\n  \"rms_m\": %.5f,\n  \"within_5cm\": %.4f,\n",
                a.vertices, a.rms_m, a.within_5cm);
    std::printf("  \"views\": %zu,\n  \"seen_samples\": %zu,\n  \"coverage_5cm\": %.4f,\n",
                views.size(), a.seen_samples, a.coverage);
    std::printf("  \"by_object\": [");
    for (std::size_t i = 0; i < a.by_object.size() && i < 5; ++i)
      std::printf("%s{\"object\": \"%s\", \"vertices\": %zu, \"rms_m\": %.5f}", i ? ", " : "",
                  a.by_object[i].object.c_str(), a.by_object[i].vertices, a.by_object[i].rms_m);
    std::printf("]");
  }
  if (args.count("--trajectory"))
  {
    // The flight's clearance: base_link's signed distance to the nearest face above the floor
    // (which the MAV stands on), and how long it was under the margin.
    const double min_height_m = std::stod(args["--clearance-min-height"]);
    std::vector<double> stamps_s;
    const std::vector<Eigen::Isometry3d> poses =
        readTum(args["--trajectory"], clearance_period_s, &stamps_s);
    double min_m = INFINITY, min_t_s = 0.0;
    std::string min_object, object;
    std::size_t under_margin = 0;
    for (std::size_t i = 0; i < poses.size(); ++i)
    {
      const double c = scene->clearance(poses[i].translation(), min_height_m, &object);
      under_margin += c < clearance_margin_m;
      if (c < min_m)
      {
        min_m = c;
        min_t_s = stamps_s[i];
        min_object = object;
      }
    }
    if (!std::isfinite(min_m))
      throw std::runtime_error("no scene face reaches above --clearance-min-height");
    std::printf(
        ",\n  \"clearance\": {\"min_m\": %.4f, \"t_s\": %.3f, \"object\": \"%s\", "
        "\"min_height_m\": "
        "%.3f, \"margin_m\": %.3f, \"poses\": %zu, \"share_under_margin\": %.5f}",
        min_m, min_t_s, min_object.c_str(), min_height_m, clearance_margin_m, poses.size(),
        static_cast<double>(under_margin) / static_cast<double>(poses.size()));
  }
  mapping::VerticalStructure truth;
  if (mapping::verticalStructure(*scene, args["--structure"], &truth))
    std::printf(
        ",\n  \"structure_truth\": {\"axis_m\": [%.4f, %.4f], \"radius_m\": %.4f, "
        "\"bottom_m\": %.4f, \"top_m\": %.4f}",
        truth.axis_m.x(), truth.axis_m.y(), truth.radius_m, truth.bottom_m, truth.top_m);
  std::printf("\n}\n");
  return 0;
}
}  // namespace

int main(int argc, char** argv)
{
  try
  {
    return run(argc, argv);
  }
  catch (const std::exception& e)
  {
    std::cerr << "map_accuracy: " << e.what() << '\n';
    return 1;
  }
}
