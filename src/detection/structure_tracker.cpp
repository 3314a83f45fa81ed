#include "surface_teleop/detection/structure_tracker.h"
#include "surface_teleop/detection/front_layer.h"

#include "../sim/config_check.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace surface_teleop
{
namespace detection
{
namespace
{
constexpr double kPi = 3.14159265358979323846;

void requireValid(const StructureTrackerConfig& config)
{
  const std::string reason = validate(config);
  if (!reason.empty())
    throw std::invalid_argument("invalid structure tracker config: " + reason);
}
}  // namespace

std::string validate(const StructureTrackerConfig& c)
{
  sim::ConfigCheck check;
  check.positive("gate_m", c.gate_m)
      .positive("max_range_m", c.max_range_m)
      .nonNegative("floor_clearance_m", c.floor_clearance_m)
      .nonNegative("facade_margin_m", c.facade_margin_m)
      .require(c.max_points >= c.min_points && c.min_points >= 3,
               "min_points must be >= 3 and max_points >= min_points")
      .positive("huber_m", c.huber_m)
      .inRange("iterations", c.iterations, 1, 100)
      .positive("point_sigma_m", c.point_sigma_m)
      .inRange("independent_points", c.independent_points, 1.0, 1e6)
      .positive("min_std_m", c.min_std_m)
      .positive("facade_min_std_m", c.facade_min_std_m)
      .inRange("min_information_share", c.min_information_share, 1e-6, 1.0)
      .require(c.unobserved_std_m > c.min_std_m, "unobserved_std_m must exceed min_std_m")
      .positive("max_correction_m", c.max_correction_m)
      .require(c.max_correction_m < c.gate_m, "max_correction_m must be below gate_m")
      .positive("max_rms_m", c.max_rms_m)
      .nonNegative("max_rms_detection_ratio", c.max_rms_detection_ratio)
      .inRange("facade_max_incidence_deg", c.facade_max_incidence_deg, 1.0, 90.0)
      .inRange("facade_heading_std_deg", c.facade_heading_std_deg, 0.0, 10.0)
      .positive("facade_layer_band_m", c.facade_layer_band_m)
      .require(c.facade_layer_band_m < c.gate_m, "facade_layer_band_m must be below gate_m")
      .require(c.facade_front_layer_share > 0.0 && c.facade_front_layer_share <= 1.0,
               "facade_front_layer_share must be in (0, 1]");
  return check.error();
}

namespace
{
// The front layer of a facade's points, from their distances to the model (> 0 towards the
// sensor, all within +-gate_m): StructureTrackerConfig::facade_layer_band_m.
double frontLayerOf(const std::vector<double>& distances, double gate_m, double band_m,
                    double min_share)
{
  // Depth from the front of the gate (+gate_m), smoothed lightly (1 2 1): a layer's noise
  // spreads it over a few bins, and two layers a band apart (a beam and the columns behind it)
  // keep a valley between them.
  std::vector<double> depths;
  depths.reserve(distances.size());
  for (double d : distances)
    depths.push_back(gate_m - d);
  const FrontLayer front = frontLayer(depths, 0.0, 2.0 * gate_m, band_m, min_share, 2.0);
  std::vector<double> layer;
  layer.reserve(front.members.size());
  for (std::size_t i : front.members)
    layer.push_back(distances[i]);
  if (layer.empty())
    return gate_m - front.centre;
  const auto middle = layer.begin() + static_cast<std::ptrdiff_t>(layer.size() / 2);
  std::nth_element(layer.begin(), middle, layer.end());
  return *middle;
}

double maxRmsOf(const StructureTrackerConfig& c, const FitQuality& detection)
{
  const double detected = std::isfinite(detection.rms_residual_m) ? detection.rms_residual_m : 0.0;
  return std::max(c.max_rms_m, c.max_rms_detection_ratio * detected);
}
}  // namespace

StructureTracker::StructureTracker(const PillarFit& pillar, const Config& config)
  : config_(config), origin_M_(pillar.axis_point_m), max_rms_m_(config.max_rms_m)
{
  requireValid(config_);
  if (!origin_M_.allFinite())
    throw std::invalid_argument("structure tracker: the pillar's axis point is not finite");
  if (pillar.shape == PillarShape::kSquare)
  {
    if (!(std::isfinite(pillar.side_m) && pillar.side_m > 0.0 && std::isfinite(pillar.yaw_rad)))
      throw std::invalid_argument("structure tracker: a square pillar needs a side > 0 and a yaw");
    shape_ = Shape::kSquarePillar;
    half_side_m_ = 0.5 * pillar.side_m;
    yaw_rad_ = pillar.yaw_rad;
  }
  else
  {
    if (!(std::isfinite(pillar.radius_m) && pillar.radius_m > 0.0))
      throw std::invalid_argument("structure tracker: a round pillar needs a radius > 0");
    shape_ = Shape::kRoundPillar;
    radius_m_ = pillar.radius_m;
  }
}

StructureTracker::StructureTracker(const FacadeFit& facade, const Config& config)
  : config_(config),
    shape_(Shape::kFacade),
    origin_M_(facade.centre_m),
    max_rms_m_(maxRmsOf(config, facade.quality))
{
  requireValid(config_);
  Eigen::Vector3d n = facade.normal;
  n.z() = 0.0;
  if (!origin_M_.allFinite() || !n.allFinite() || n.norm() < 0.5 ||
      !(std::isfinite(facade.width_m) && facade.width_m > 0.0) ||
      !(std::isfinite(facade.height_m) && facade.height_m > 0.0))
    throw std::invalid_argument(
        "structure tracker: a facade needs a finite centre, a horizontal normal and a size > 0");
  normal_M_ = n.normalized();
  along_M_ = normal_M_.cross(Eigen::Vector3d::UnitZ()).normalized();
  half_width_m_ = 0.5 * facade.width_m + config_.facade_margin_m;
  half_height_m_ = 0.5 * facade.height_m + config_.facade_margin_m;
}

double StructureTracker::signedDistance(const Eigen::Vector3d& p_M, Eigen::Vector3d* gradient) const
{
  switch (shape_)
  {
    case Shape::kFacade:
      *gradient = normal_M_;
      return normal_M_.dot(p_M - origin_M_);
    case Shape::kRoundPillar:
    {
      const Eigen::Vector2d r = (p_M - origin_M_).head<2>();
      const double norm = r.norm();
      const Eigen::Vector2d dir =
          norm > 1e-9 ? Eigen::Vector2d(r / norm) : Eigen::Vector2d::UnitX();
      *gradient = Eigen::Vector3d(dir.x(), dir.y(), 0.0);
      return norm - radius_m_;
    }
    case Shape::kSquarePillar:
      break;
  }
  // The square section in its own axes (x along the face normal at yaw_rad).
  const double c = std::cos(yaw_rad_), s = std::sin(yaw_rad_);
  const Eigen::Vector2d d = (p_M - origin_M_).head<2>();
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const Eigen::Vector2d q = local.cwiseAbs() - Eigen::Vector2d::Constant(half_side_m_);
  const Eigen::Vector2d outside = q.cwiseMax(0.0);
  const Eigen::Vector2d sign(local.x() >= 0.0 ? 1.0 : -1.0, local.y() >= 0.0 ? 1.0 : -1.0);
  double distance;
  Eigen::Vector2d g_local;
  if (outside.squaredNorm() > 0.0)
  {
    distance = outside.norm();
    g_local = sign.cwiseProduct(outside) / distance;  // from the nearest face or corner
  }
  else
  {
    // Inside: the nearest face.
    const int axis = q.x() > q.y() ? 0 : 1;
    distance = q(axis);
    g_local = Eigen::Vector2d::Zero();
    g_local(axis) = sign(axis);
  }
  *gradient =
      Eigen::Vector3d(c * g_local.x() - s * g_local.y(), s * g_local.x() + c * g_local.y(), 0.0);
  return distance;
}

bool StructureTracker::inExtent(const Eigen::Vector3d& p_M) const
{
  if (shape_ != Shape::kFacade)
    return p_M.z() >= origin_M_.z() + config_.floor_clearance_m;
  const Eigen::Vector3d d = p_M - origin_M_;
  return std::abs(d.dot(along_M_)) <= half_width_m_ && std::abs(d.z()) <= half_height_m_;
}

StructureAlignment StructureTracker::align(const std::vector<Eigen::Vector3d>& points_M,
                                           const Eigen::Vector3d& sensor_M) const
{
  StructureAlignment out;
  // The points on the structure at the estimate: finite, in range, above its floor, near it.
  // A facade whose gate follows the fit takes the points within gate_m + max_correction_m here
  // and gates them about the moved model at each iteration below.
  const bool regate = shape_ == Shape::kFacade && config_.facade_gate_follows_fit;
  const double pre_gate_m = regate ? config_.gate_m + config_.max_correction_m : config_.gate_m;
  std::vector<Eigen::Vector3d> used;
  used.reserve(points_M.size());
  const double max_range_sq = config_.max_range_m * config_.max_range_m;
  // A facade's points seen obliquely (from above) are left out: cos of the largest incidence.
  const double min_cos_incidence =
      shape_ == Shape::kFacade && config_.facade_max_incidence_deg < 90.0
          ? std::cos(config_.facade_max_incidence_deg * kPi / 180.0)
          : -1.0;
  Eigen::Vector3d gradient;
  std::size_t oblique = 0;  // on the structure but seen too obliquely
  for (const Eigen::Vector3d& p : points_M)
  {
    if (!p.allFinite() || (p - sensor_M).squaredNorm() > max_range_sq || !inExtent(p) ||
        std::abs(signedDistance(p, &gradient)) > pre_gate_m)
      continue;
    const Eigen::Vector2d sight = (p - sensor_M).head<2>();
    if (min_cos_incidence > 0.0 &&
        std::abs(normal_M_.head<2>().dot(sight)) < min_cos_incidence * sight.norm())
      ++oblique;
    else
      used.push_back(p);
  }
  if (used.size() > config_.max_points)
  {
    // Evenly spaced over the cloud's order (the image's rows): keeps its spatial spread.
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(config_.max_points);
    const double step = static_cast<double>(used.size()) / static_cast<double>(config_.max_points);
    for (std::size_t i = 0; i < config_.max_points; ++i)
      kept.push_back(used[static_cast<std::size_t>(i * step)]);
    used.swap(kept);
  }
  // Within the gate at the estimate (the facade's pre-gate took more).
  out.points = static_cast<std::size_t>(std::count_if(
      used.begin(), used.end(),
      [&](const Eigen::Vector3d& p)
      { return !regate || std::abs(signedDistance(p, &gradient)) <= config_.gate_m; }));
  if (out.points < config_.min_points)
  {
    std::ostringstream reason;
    reason << out.points << " points on the structure (min_points " << config_.min_points << ")";
    if (oblique > 0)
      reason << ", " << oblique << " more seen more than " << config_.facade_max_incidence_deg
             << " deg off its normal (facade_max_incidence_deg)";
    out.reason = reason.str();
    return out;
  }

  // Gauss-Newton on the translation t: r_i(t) = sd(p_i + t), d r_i / d t = gradient_i.
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  double weighted_sq = 0.0, weight_sum = 0.0, weighted_lever = 0.0;
  for (int iteration = 0; iteration < config_.iterations; ++iteration)
  {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    weighted_sq = weight_sum = weighted_lever = 0.0;
    std::size_t in_gate = 0;
    for (const Eigen::Vector3d& p : used)
    {
      const double r = signedDistance(p + t, &gradient);
      if (regate && std::abs(r) > config_.gate_m)
        continue;
      ++in_gate;
      const double w = std::abs(r) <= config_.huber_m ? 1.0 : config_.huber_m / std::abs(r);
      H += w * gradient * gradient.transpose();
      b -= w * r * gradient;
      weighted_sq += w * r * r;
      weight_sum += w;
      weighted_lever += w * along_M_.dot(p - sensor_M);
    }
    information = H;
    out.points = in_gate;
    // Unobserved directions (vertical, along a face) have no information: a tiny damping keeps
    // them at zero step.
    const double damping = 1e-9 * std::max(H.trace(), 1.0);
    const Eigen::Vector3d step = (H + damping * Eigen::Matrix3d::Identity()).ldlt().solve(b);
    t += step;
    if (step.norm() < 1e-5)
      break;
  }
  out.rms_m = std::sqrt(weighted_sq / std::max(weight_sum, 1e-12));
  out.correction_m = t;

  // Covariance: (sum of w g g^T)^-1 sigma^2, with the points counted at most as
  // independent_points, on the observed directions.
  const double count_scale = std::min(
      1.0, config_.independent_points / static_cast<double>(std::max<std::size_t>(out.points, 1)));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information * count_scale);
  const double strongest = eigen.eigenvalues().maxCoeff();
  const double min_std_m = shape_ == Shape::kFacade
                               ? std::max(config_.min_std_m, config_.facade_min_std_m)
                               : config_.min_std_m;
  Eigen::Vector3d variance;
  for (int i = 0; i < 3; ++i)
  {
    const double lambda = eigen.eigenvalues()(i);
    if (strongest > 0.0 && lambda >= config_.min_information_share * strongest)
    {
      const double std_m = std::max(config_.point_sigma_m / std::sqrt(lambda), min_std_m);
      variance(i) = std_m * std_m;
      ++out.observed_directions;
    }
    else
    {
      variance(i) = config_.unobserved_std_m * config_.unobserved_std_m;
      // No information there: the step along it is the damping's, i.e. none.
      out.correction_m -=
          eigen.eigenvectors().col(i).dot(out.correction_m) * eigen.eigenvectors().col(i);
    }
  }
  out.covariance = eigen.eigenvectors() * variance.asDiagonal() * eigen.eigenvectors().transpose();
  if (shape_ == Shape::kFacade)
  {
    // A heading error e moves the points across the facade by e times their lateral distance:
    // the fix is uncertain by that much more across it.
    out.lateral_lever_m = weighted_lever / std::max(weight_sum, 1e-12);
    const double heading_m = config_.facade_heading_std_deg * kPi / 180.0 * out.lateral_lever_m;
    out.covariance += heading_m * heading_m * normal_M_ * normal_M_.transpose();
    std::vector<double> distances;
    distances.reserve(used.size());
    for (const Eigen::Vector3d& p : used)
    {
      const double r = signedDistance(p + t, &gradient);
      if (std::abs(r) <= config_.gate_m)
        distances.push_back(r);
    }
    if (!distances.empty())
      out.front_layer_m = frontLayerOf(distances, config_.gate_m, config_.facade_layer_band_m,
                                       config_.facade_front_layer_share);
  }

  std::ostringstream reason;
  reason.precision(3);
  if (out.points < config_.min_points)  // the gate, moved with the fit, left too few
    reason << out.points << " points on the structure after the fit (min_points "
           << config_.min_points << ")";
  else if (out.observed_directions == 0)
    reason << "the points constrain no direction";
  else if (out.correction_m.norm() > config_.max_correction_m)
    reason << "correction " << 100.0 * out.correction_m.norm() << " cm (max_correction_m "
           << 100.0 * config_.max_correction_m << " cm)";
  else if (out.rms_m > max_rms_m_)
    reason << "the points lie " << 100.0 * out.rms_m << " cm RMS off the structure (at most "
           << 100.0 * max_rms_m_ << " cm: max_rms_m, max_rms_detection_ratio)";
  out.reason = reason.str();
  out.valid = out.reason.empty();
  return out;
}

FacadeFit facadeAnchoredOnPlan(const FacadeFit& seen, const Eigen::Vector3d& surface_point_M,
                               double standoff_m, double* shift_m)
{
  // seen.normal points from the facade towards the sensor, i.e. towards the planned surface.
  const double planned = seen.normal.dot(surface_point_M) - standoff_m;
  const double shift = planned - seen.normal.dot(seen.centre_m);
  FacadeFit anchored = seen;
  anchored.centre_m += shift * seen.normal;
  anchored.distance_m = standoff_m;
  if (shift_m)
    *shift_m = shift;
  return anchored;
}

FacadeFit facadeParallelTo(const FacadeFit& seen, const Eigen::Vector3d& normal,
                           double max_angle_rad, std::string* reason)
{
  Eigen::Vector3d planned(normal.x(), normal.y(), 0.0);
  std::ostringstream why;
  why.precision(3);
  if (!normal.allFinite() || planned.norm() < 0.5 * normal.norm() || planned.norm() < 1e-9)
    why << "the planned normal is not horizontal";
  else
  {
    planned.normalize();
    const Eigen::Vector3d seen_normal = Eigen::Vector3d(seen.normal.x(), seen.normal.y(), 0.0);
    const double angle = std::atan2(seen_normal.cross(planned).norm(), seen_normal.dot(planned));
    if (!(angle <= max_angle_rad))
      why << "the facade faces " << angle * 180.0 / kPi << " deg off the planned plane (at most "
          << max_angle_rad * 180.0 / kPi << ")";
  }
  if (reason)
    *reason = why.str();
  if (!why.str().empty())
    return seen;
  FacadeFit turned = seen;
  turned.normal = planned;
  turned.u1 = Eigen::Vector3d::UnitZ().cross(planned);  // u1 x z = the normal
  return turned;
}

FacadeFit facadeReferencedOnCloud(const FacadeFit& facade,
                                  const std::vector<Eigen::Vector3d>& points_M,
                                  const Eigen::Vector3d& sensor_M,
                                  const StructureTrackerConfig& config, double* shift_m,
                                  std::string* reason, double* relief_offset_m)
{
  FacadeFit referenced = facade;
  double shift = 0.0, relief = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  for (int round = 0; round < 3; ++round)
  {
    const StructureAlignment a = StructureTracker(referenced, config).align(points_M, sensor_M);
    if (!a.valid)
    {
      // Nothing measured on the cloud: the detector's facade as it was.
      referenced = facade;
      shift = 0.0;
      relief = std::numeric_limits<double>::quiet_NaN();
      why = a.reason;
      break;
    }
    // The cloud lies on the facade once moved by the correction: the facade lies on the cloud
    // once moved by minus it (along the normal: the only direction a facade's fix observes).
    const Eigen::Vector3d normal = referenced.normal.normalized();
    const double step = -normal.dot(a.correction_m);
    // The front layer is found about the fitted model, which the step moves the facade onto.
    relief = -a.front_layer_m;
    referenced.centre_m += step * normal;
    referenced.distance_m -= step;
    shift += step;
    if (std::abs(step) < 1e-3)
      break;
  }
  if (shift_m)
    *shift_m = shift;
  if (reason)
    *reason = why;
  if (relief_offset_m)
    *relief_offset_m = relief;
  return referenced;
}

FacadeReference::FacadeReference(std::size_t max_views, double min_spacing_m)
  : max_views_(max_views), min_spacing_m_(min_spacing_m)
{
  if (max_views_ == 0)
    throw std::invalid_argument("facade reference: max_views must be >= 1");
  if (!(std::isfinite(min_spacing_m_) && min_spacing_m_ >= 0.0))
    throw std::invalid_argument("facade reference: min_spacing_m must be >= 0");
}

bool FacadeReference::add(double relief_offset_m, const Eigen::Vector3d& sensor_M)
{
  if (complete() || !std::isfinite(relief_offset_m) || !sensor_M.allFinite())
    return false;
  for (const Eigen::Vector3d& other : sensors_M_)
    if ((other - sensor_M).norm() < min_spacing_m_)
      return false;
  offsets_m_.push_back(relief_offset_m);
  sensors_M_.push_back(sensor_M);
  return true;
}

double FacadeReference::offset_m() const
{
  if (offsets_m_.empty())
    return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> sorted = offsets_m_;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  return n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
}

double FacadeReference::ownFrontCorrection_m(double relief_offset_m, double limit_m) const
{
  const double median = offset_m();
  if (!std::isfinite(median) || !std::isfinite(relief_offset_m) || !(limit_m > 0.0))
    return 0.0;
  return std::max(-limit_m, std::min(limit_m, relief_offset_m - median));
}

}  // namespace detection
}  // namespace surface_teleop
