#include "surface_teleop/teleop/sbus_calibration.h"

#include <algorithm>

namespace surface_teleop
{
namespace teleop
{
double ChannelCalibration::normalize(std::uint16_t raw) const
{
  const double offset = static_cast<double>(raw) - centre;
  const double half_range = offset < 0.0 ? centre - min : max - centre;
  return std::clamp(offset / half_range, -1.0, 1.0);
}

bool ChannelCalibration::plausible(std::uint16_t raw, double margin) const
{
  return raw >= min - margin * (centre - min) && raw <= max + margin * (max - centre);
}

std::string validate(const ChannelCalibration& calibration)
{
  if (!(calibration.min < calibration.centre && calibration.centre < calibration.max))
  {
    return "needs min < centre < max, got " + std::to_string(calibration.min) + " / " +
           std::to_string(calibration.centre) + " / " + std::to_string(calibration.max);
  }
  if (calibration.max > SbusFrame::kChannelMax)
  {
    return "max " + std::to_string(calibration.max) + " is above the 11-bit range (2047)";
  }
  return "";
}

}  // namespace teleop
}  // namespace surface_teleop
