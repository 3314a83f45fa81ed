// Flight battery (DJI TB47D: 6S LiPo, 4500 mAh) draining with the thrust produced. The current
// grows as thrust^1.5 (momentum theory: induced power ~ T^(3/2)). Not thread-safe.
#pragma once

#include <string>

namespace surface_teleop
{
namespace sim
{
class BatteryModel
{
public:
  struct Config
  {
    double capacity_ah = 4.5;
    double full_voltage_v = 25.2;   // 6 x 4.2 V
    double empty_voltage_v = 21.0;  // 6 x 3.5 V under load
    double hover_current_a = 16.0;  // about 17 min of hover with the 3 kg payload
    double idle_current_a = 0.5;    // avionics with motors stopped
    // Charge at start, so that a test reaches the failsafe's levels in a few seconds.
    double initial_charge_percent = 100.0;
  };

  explicit BatteryModel(const Config& config);

  // thrust_ratio_to_hover: produced thrust over hover thrust (0 when motors are off).
  void step(double thrust_ratio_to_hover, double dt_s);

  double charge_ah() const
  {
    return charge_ah_;
  }
  double percentage() const  // 0-1
  {
    return charge_ah_ / config_.capacity_ah;
  }
  double voltage() const;
  double current_a() const  // drawn from the battery, positive
  {
    return current_a_;
  }
  const Config& config() const
  {
    return config_;
  }

private:
  Config config_;
  double charge_ah_;
  double current_a_ = 0.0;
};

std::string validate(const BatteryModel::Config& config);

}  // namespace sim
}  // namespace surface_teleop
