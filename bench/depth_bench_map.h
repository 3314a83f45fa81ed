// The depth benchmark's map section: what the mapper makes of the robotics preset's depth on the
// wagon's side (the tunnel mission's bland panels), before and after issue 12.
#pragma once

#include "surface_teleop/vision/elas_matcher.h"

#include <string>
#include <utility>
#include <vector>

namespace depth_bench
{
// Renders a pass along the wagon's side (config/scenes/warehouse.yaml, mission "tunnel"),
// matches each frame with every named matcher configuration (the stereo_depth node's 96
// disparities), integrates the depth into the mapper's TSDF and prints, per configuration, the
// share of the wagon's true surface seen by the camera that the mesh covers within 5 cm and the
// RMS distance of the mesh's vertices to the true surfaces.
void printWagonMapCompleteness(
    const std::string& source_dir,
    const std::vector<std::pair<std::string, surface_teleop::vision::ElasConfig>>& configs);

}  // namespace depth_bench
