// Where the MAV is relative to the structure the operator accepted, in flight: the structure
// fit before take-off (a round or square pillar, or a facade: structure_detector.h) stays where
// it was found in the map, and every stereo cloud taken in flight, expressed in map through the
// state estimate of its time, should lie on it. When the estimate has drifted by e, the cloud
// lies e off the structure: the translation that puts the cloud back on it is -e, measured along
// the directions the structure's visible faces constrain (across a facade; around a pillar both
// horizontal directions when two faces or enough of a round one are seen). The state estimator
// fuses it as a position fix (state_estimator.h, PositionFix) against the VO's drift: the
// surface is defined relative to the structure, so holding the MAV relative to what the camera
// sees of it keeps the distance to it right even when the VO or the detection are off.
//
// Method: a robust (Huber) Gauss-Newton fit of a translation to the points' signed distances to
// the structure model, on the points within gate_m of it. Its information is the points' normals'
// scatter; stereo points are not independent (one disparity bias moves a whole face), so at most
// independent_points of them count, and the result is refused when it moves more than
// max_correction_m or leaves the points' RMS distance above max_rms_m. A facade's points seen
// obliquely are not used (facade_max_incidence_deg), and its fix allows for the estimate's
// heading error times the points' mean distance along it from the camera. Each facade view
// also gives its front layer, drift-free relative to its fit: a facade with relief is placed
// from its front by the median of that offset over views (FacadeReference).
//
// No ROS. Frames: map (ENU, z up, m). align() is const: thread-safe.
#pragma once

#include "surface_teleop/detection/structure_detector.h"

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace detection
{
struct StructureTrackerConfig
{
  double gate_m = 0.3;             // a point farther from the model is not the structure
  double max_range_m = 8.0;        // from the sensor: farther stereo points are too noisy
  double floor_clearance_m = 0.3;  // a point lower above the structure's floor is the floor
  // A facade's points are taken within its fitted extent plus this margin each way (what was
  // seen of it when accepted; a wide facade continues beyond).
  double facade_margin_m = 2.0;
  std::size_t max_points = 4000;  // evenly sub-sampled beyond this
  std::size_t min_points = 150;   // fewer on the structure: no fix
  double huber_m = 0.03;          // residuals beyond are down-weighted (Huber)
  int iterations = 6;
  double point_sigma_m = 0.03;     // one point's noise at the inspection distance
  double independent_points = 50;  // correlated stereo errors: at most this many count
  double min_std_m = 0.01;         // floor on a fused direction's standard deviation
  // A facade's floor: a fix across a facade that is not one flat face is worth what the mix of
  // its parts in view makes of it, not its points' noise (the mezzanine's front: 2.8 cm RMS on
  // the true pose, detection_rendered_fixes_test). The larger of the two floors applies.
  double facade_min_std_m = 0.03;
  // Directions whose information is below this share of the strongest one's are not observed
  // (along a single face, up a pillar): they get unobserved_std_m.
  double min_information_share = 0.05;
  double unobserved_std_m = 100.0;
  double max_correction_m = 0.25;  // a larger one: the estimate or the model is wrong
  double max_rms_m = 0.06;         // RMS distance of the used points to the model after the fit
  // A facade's: max_rms_m or this times the detection's own RMS when larger: a facade that is
  // not one flat face (a mezzanine's beam, columns and railing) fits no better in flight than
  // when it was found. (A pillar's section is modelled: max_rms_m.)
  double max_rms_detection_ratio = 1.3;
  // A facade's gate follows the fit: at each iteration the points within gate_m of the model
  // moved by the correction so far (of those within gate_m + max_correction_m of it at the
  // estimate). A gate fixed about the estimate takes in the relief on the side the points moved
  // to and loses it on the other: on the mezzanine's front a fix then measured 53-92 % of a drift
  // of 8 cm and ever less of a larger one, and the estimator, which takes a fix for all of it,
  // settled wherever a view's error put it (a plane flight went 16 cm off with fixes agreeing).
  bool facade_gate_follows_fit = true;
  // A facade's points seen obliquely are left out: those whose line of sight, seen from above,
  // is more than this off the facade's normal (deg; 90: none left out). At a grazing angle the
  // relief shows its sides (a column's flank, not its face), and an error e of the estimate's
  // heading moves a point at a lateral distance l along the normal by e l: a view turned away in
  // a spin sees only such points, and its fixes were 5-11 cm off on the mezzanine's front.
  double facade_max_incidence_deg = 35.0;
  // The estimate's heading error (deg, 1 sigma) a facade's fix allows for: turned by e about
  // the sensor, points at a mean lateral distance l (along the facade, from the sensor) move
  // by e l across it, so a view that sees the facade to one side claims that much less (a
  // frontal view, with l near 0, none). 0: not allowed for.
  double facade_heading_std_deg = 0.5;
  // A facade's front layer in each view (StructureAlignment::front_layer_m): along the normal,
  // the used points' distances to the fitted model are histogrammed in bins of a third of
  // facade_layer_band_m (lightly smoothed, 1 2 1); the bin nearest the sensor with at least
  // facade_front_layer_share of the fullest one's points starts the front layer, whose points
  // within half the band of its local maximum give its offset (their median). The band: 2.5
  // sigma of a point's noise at the inspection distance.
  double facade_layer_band_m = 0.075;
  double facade_front_layer_share = 0.3;
};

// Empty when valid; otherwise names the first bad field.
std::string validate(const StructureTrackerConfig& config);

struct StructureAlignment
{
  bool valid = false;
  std::string reason;      // why not valid
  std::size_t points = 0;  // used (within the gate, after sub-sampling)
  // Add to the estimate's position: the cloud then lies on the structure.
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();
  // Of the correction (and of the fixed position), map frame; unobserved directions carry
  // unobserved_std_m.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  int observed_directions = 0;
  double rms_m = 0.0;  // of the used points' distances to the model, after the fit
  // A facade's: the used points' mean distance from the sensor along the facade (m, signed),
  // the lever of a heading error (facade_heading_std_deg). 0 for a pillar.
  double lateral_lever_m = 0.0;
  // A facade's: where the used points' front layer lies from the fitted model (m along the
  // normal, > 0 in front of it, towards the sensor; facade_layer_band_m), NaN for a pillar. The
  // fit is the Huber centre of whatever relief the view holds (beams, columns, railings); its
  // front layer is the structure's face nearest the camera. Both are measured in the same
  // cloud through the same pose, so their difference does not depend on the estimate's drift:
  // how far the view's mix of the relief puts the fit behind the front.
  double front_layer_m = std::numeric_limits<double>::quiet_NaN();
};

class StructureTracker
{
public:
  using Config = StructureTrackerConfig;

  // Throws std::invalid_argument naming the first bad field, or when the fit is not a structure
  // (a pillar without a positive size, a facade without a horizontal normal).
  StructureTracker(const PillarFit& pillar, const Config& config = Config());
  StructureTracker(const FacadeFit& facade, const Config& config = Config());

  // `points_M`: a cloud in map through the estimate; `sensor_M`: the camera's position.
  StructureAlignment align(const std::vector<Eigen::Vector3d>& points_M,
                           const Eigen::Vector3d& sensor_M) const;

  // Signed distance of a point to the structure's surface (m, > 0 outside) and its gradient.
  double signedDistance(const Eigen::Vector3d& p_M, Eigen::Vector3d* gradient) const;

private:
  enum class Shape
  {
    kRoundPillar,
    kSquarePillar,
    kFacade
  };
  bool inExtent(const Eigen::Vector3d& p_M) const;

  Config config_;
  Shape shape_;
  Eigen::Vector3d origin_M_;  // pillar: axis point at the floor; facade: centre
  double radius_m_ = 0.0;     // round pillar
  double half_side_m_ = 0.0;  // square pillar
  double yaw_rad_ = 0.0;      // square pillar: a face's normal
  Eigen::Vector3d normal_M_ = Eigen::Vector3d::UnitX();  // facade
  Eigen::Vector3d along_M_ = Eigen::Vector3d::UnitY();   // facade
  double max_rms_m_ = 0.0;  // max_rms_m, for a facade at least its detection's RMS times the ratio
  double half_width_m_ = 0.0;   // facade
  double half_height_m_ = 0.0;  // facade
};

// An anchor on the plan: a facade seen in flight through a drifted estimate lies where the drift
// puts it, while the planned surface (a plane `standoff_m` in front of the facade, placed from
// the take-off pose) says where it is. Returns the facade moved along its normal so that it lies
// standoff_m behind `surface_point_M` (a point of the planned plane: the controller's reference
// on it), and in `shift_m` how far it moved along its normal (towards the sensor: > 0): minus
// the estimate's drift along the normal since take-off. Tracking that facade corrects the drift
// before the accept too; tracking the seen one only holds the estimate where it was then.
FacadeFit facadeAnchoredOnPlan(const FacadeFit& seen, const Eigen::Vector3d& surface_point_M,
                               double standoff_m, double* shift_m);

// The facade turned about its centre to face along `normal` (horizontal; the planned plane's,
// from the facade towards the MAV). A facade's heading from one view is uncertain by tenths of
// a degree (0.1-0.9 deg on the mezzanine's front, 9 m of it seen from 4 m), and a fix far along
// it carries that times the distance: 0.7 deg over the 15 m to the plane mission's far end put
// the tracked front 18 cm deep there, and the estimate with it. An anchored facade is the one
// the plan was drawn parallel to: its heading is the plan's. Returns `seen` unchanged, with
// `reason` (may be null) saying why, when `normal` is not horizontal or the two differ by more
// than `max_angle_rad` (then the plan is not of this facade); `reason` is cleared otherwise.
FacadeFit facadeParallelTo(const FacadeFit& seen, const Eigen::Vector3d& normal,
                           double max_angle_rad, std::string* reason);

// The facade as the tracker sees it: the detector places a facade on its front layer (RANSAC on
// the layer it chose), the tracker on the Huber centre of everything within gate_m of it. On a
// facade that is not one flat face (a mezzanine's beam, columns, railing and what stands on
// them, spread over +-0.3 m) the two disagree by centimetres on the very same cloud (2.1 cm on
// the mezzanine's front from the hover), and tracking the detector's plane would hold the
// estimate that far off from the first fix on. Returns `facade` moved along its normal so that
// the tracker aligns `points_M` (the cloud it was detected in, in map) with no correction, i.e.
// the structure the tracker measures later views against is the one it measured in that view.
// The fit is repeated (the gate follows the moved facade) until it moves less than 1 mm, at
// most three times. `shift_m` (may be null): how far it moved along its normal (> 0: towards
// the sensor). When the cloud gives no valid alignment the facade is returned unmoved and
// `reason` (may be null) says why; otherwise `reason` is cleared. `relief_offset_m` (may be
// null): how far the returned facade lies in front of the cloud's front layer as the tracker
// finds it (minus StructureAlignment::front_layer_m; NaN without a valid alignment).
FacadeFit facadeReferencedOnCloud(const FacadeFit& facade,
                                  const std::vector<Eigen::Vector3d>& points_M,
                                  const Eigen::Vector3d& sensor_M,
                                  const StructureTrackerConfig& config, double* shift_m,
                                  std::string* reason, double* relief_offset_m = nullptr);

// Where a facade with relief is tracked from its front: the median over views of how far the
// tracker's fit lies in front of the view's front layer (StructureAlignment::front_layer_m, with
// the sign turned; facadeReferencedOnCloud's relief_offset_m for the detection cloud). Each
// view's offset is measured in its own cloud, so the estimate's drift does not enter it; one
// view's mix of the relief (more columns, less beam) does, and the median over views spread
// along the facade averages it. A view is taken only when its camera lies at least
// `min_spacing_m` from every taken view's (views from one spot see one mix), and at most
// `max_views` are taken.
class FacadeReference
{
public:
  // Throws std::invalid_argument when max_views is 0 or min_spacing_m is negative or not finite.
  FacadeReference(std::size_t max_views, double min_spacing_m);

  // True when the view was taken (the offset may have changed); false when it is full, the
  // offset is not finite or the camera is too near a taken view's.
  bool add(double relief_offset_m, const Eigen::Vector3d& sensor_M);

  double offset_m() const;  // the median of the taken views' offsets; NaN before any

  // What to add to a view's correction along the facade's normal so that the view's own front
  // layer, not its fit, lies on the front: its relief offset minus offset_m(), within
  // +-limit_m (a view whose front layer was found on another of the relief's layers moves its
  // fix by limit_m at most). 0 before any view, for a non-finite offset, or with limit_m 0.
  // The fit follows the view's mix of the relief (2.3 cm RMS about the median on the
  // mezzanine's front); its front layer is one face (1.0 cm RMS with a limit of 4 cm).
  double ownFrontCorrection_m(double relief_offset_m, double limit_m) const;
  std::size_t views() const
  {
    return offsets_m_.size();
  }
  bool complete() const
  {
    return offsets_m_.size() >= max_views_;
  }

private:
  std::size_t max_views_;
  double min_spacing_m_;
  std::vector<double> offsets_m_;
  std::vector<Eigen::Vector3d> sensors_M_;
};

}  // namespace detection
}  // namespace surface_teleop
