// The mapper's test and benchmark data: depth frames of the simulated warehouse as the node
// gets them (the simulator's stereo pair matched by the stereo_depth node's matcher) along the
// cylinder mission's orbit, and the mesh's accuracy against the scene's true geometry. Also
// the flight report's map figures (tools/map_accuracy: a saved mesh against the scene, along
// the flown trajectory). Simulation only (links the simulator and the vision library).
#pragma once

#include "surface_teleop/mapping/block_mesher.h"
#include "surface_teleop/mapping/tsdf_map.h"
#include "surface_teleop/sim/scene.h"

#include <Eigen/Geometry>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace mapping
{
struct OrbitSpec
{
  // The cylinder mission (config/surfaces/cylinder.yaml): 4.5 m around the pillar's axis at the
  // map origin, the stereo rig facing the axis.
  double radius_m = 4.5;
  double start_deg = 180.0;  // the take-off side (initial pose x = -7 m)
  double arc_deg = 90.0;
  // Height of base_link, from start to end along the arc (a slow climb, as in the mission).
  double start_height_m = 2.5;
  double end_height_m = 4.0;
  int frames = 60;           // evenly spread over the arc
  double max_depth_m = 6.0;  // depth beyond this is dropped, as by the mapper
};

struct MappingFrame
{
  DepthImage depth;                 // from the stereo matcher, the node's input
  std::vector<float> true_depth_m;  // the renderer's, same layout (+inf: nothing)
  Eigen::Isometry3d T_M_C;          // the left optical frame in the map frame
};

// Renders and matches the frames of `orbit` in config/scenes/warehouse.yaml (origin
// "cylinder") with the camera of config/m100_sim.yaml and the stereo_depth node's matcher.
std::vector<MappingFrame> orbitFrames(const std::string& source_dir, const OrbitSpec& orbit,
                                      std::shared_ptr<const sim::Scene>* scene);

struct ObjectAccuracy
{
  std::string object;  // the scene object nearest to the vertices
  std::size_t vertices = 0;
  double rms_m = 0.0;
};

struct MeshAccuracy
{
  std::size_t vertices = 0;
  double rms_m = 0.0;       // of the vertices' distances to the nearest true surface
  double within_5cm = 0.0;  // share of the vertices within 5 cm of it
  // The same by nearest object, largest share of the squared error first.
  std::vector<ObjectAccuracy> by_object;
  // Samples (2 cm apart) of the inspected structure's true surface seen by at least one frame
  // in its depth range, and the share of them with a mesh vertex within 5 cm.
  std::size_t seen_samples = 0;
  double coverage = 0.0;
};

// The mesh against `scene`; `structure` is the name prefix of the inspected objects
// ("pillar"); `max_depth_m` the range a sample must be seen within. `frames` need only their
// pose, the depth image's intrinsics and the true depth.
MeshAccuracy evaluateMesh(const BlockMesher& mesher, const sim::Scene& scene,
                          const std::vector<MappingFrame>& frames, const std::string& structure,
                          double max_depth_m);
// The same on a mesh's vertices (e.g. read back from a saved PLY).
MeshAccuracy evaluateVertices(const std::vector<Eigen::Vector3f>& vertices, const sim::Scene& scene,
                              const std::vector<MappingFrame>& frames, const std::string& structure,
                              double max_depth_m);

// What the simulated camera (config/m100_sim.yaml's) saw from each left optical pose: the true
// depth only (no matching), for the coverage of evaluateVertices along a flown trajectory.
std::vector<MappingFrame> trueDepthViews(std::shared_ptr<const sim::Scene> scene,
                                         const std::vector<Eigen::Isometry3d>& T_M_C);

// A vertical structure's true section, for the detector's error: the centre of the object's
// horizontal extent and the radius of the smallest circle about it holding its corners (a box
// pillar's circumscribed radius). False when the scene has no object of that exact name.
struct VerticalStructure
{
  Eigen::Vector2d axis_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double bottom_m = 0.0, top_m = 0.0;
};
bool verticalStructure(const sim::Scene& scene, const std::string& object,
                       VerticalStructure* structure);

}  // namespace mapping
}  // namespace surface_teleop
