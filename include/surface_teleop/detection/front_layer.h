// The front layer of a structure seen in depth: a facade has layers (a mezzanine's edge beam,
// the columns and railing behind it, racks and goods a metre further), and what the MAV meets
// first, and what a fix or a plane must be placed on, is the nearest one that holds a real
// share of the points, not the plane a fit puts between them.
//
// Method: the points' depths (along the facade's normal, from the front: smaller is nearer the
// sensor) are histogrammed in bins of band_m / 3 over [lo, hi], smoothed with the kernel
// (1, centre_weight, 1); the nearest bin with at least min_share of the fullest one, climbed to
// its local maximum, is the front layer: its centre, and the points within band_m / 2 of it.
// The detector smooths over three equal bins (centre_weight 1: one peak per band_m), the
// tracker with (1 2 1) (centre_weight 2: two layers a band apart keep a valley between them).
//
// No ROS.
#pragma once

#include <cstddef>
#include <vector>

namespace surface_teleop
{
namespace detection
{
struct FrontLayer
{
  double centre = 0.0;               // depth of the front layer's bin centre
  std::vector<std::size_t> members;  // indices of the depths within band_m / 2 of it
};

// depths must not be empty and hi >= lo; depths outside [lo, hi] count in the end bins.
FrontLayer frontLayer(const std::vector<double>& depths, double lo, double hi, double band_m,
                      double min_share, double centre_weight);

}  // namespace detection
}  // namespace surface_teleop
