// Per-channel calibration of an RC transmitter seen through SBUS: the raw values at the two
// stick ends and at the centre, measured once per transmitter (they differ between brands;
// FrSky sends 172 / 992 / 1811 at +-100 %). Pure functions, thread-safe.
#pragma once

#include "surface_teleop/teleop/sbus_decoder.h"

#include <array>
#include <cstdint>
#include <string>

namespace surface_teleop
{
namespace teleop
{
struct ChannelCalibration
{
  std::uint16_t min = 172;
  std::uint16_t centre = 992;
  std::uint16_t max = 1811;

  // Maps raw to [-1, 1], linearly on each side of the centre so that an off-centre trim does
  // not make one direction faster than the other; values beyond min/max are clamped.
  double normalize(std::uint16_t raw) const;
  // False when `raw` lies beyond min or max by more than `margin` of that side's half range:
  // not a stick at full deflection but a corrupted value (0, 2047).
  bool plausible(std::uint16_t raw, double margin) const;
};

struct SbusCalibration
{
  std::array<ChannelCalibration, SbusFrame::kChannelCount> channels{};  // channel 1 first
};

// Empty when min < centre < max <= 2047, else what is wrong.
std::string validate(const ChannelCalibration& calibration);

}  // namespace teleop
}  // namespace surface_teleop
