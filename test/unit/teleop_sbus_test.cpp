// The SBUS path: bytes on the serial line -> frames -> calibrated operator input.
#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/sbus_calibration.h"
#include "surface_teleop/teleop/sbus_decoder.h"

#include <gtest/gtest.h>

namespace surface_teleop
{
namespace teleop
{
namespace
{
// Frame period of a receiver in "high speed" mode; well above the 3 ms gap threshold.
constexpr double kFramePeriodS = 0.007;

SbusFrame frameWith(std::uint16_t base)
{
  SbusFrame frame;
  for (std::size_t i = 0; i < SbusFrame::kChannelCount; ++i)
  {
    frame.channels[i] = static_cast<std::uint16_t>((base + 97 * i) % 2048);
  }
  return frame;
}

std::vector<SbusFrame> feedAll(SbusDecoder* decoder, const std::vector<std::uint8_t>& bytes,
                               double time_s)
{
  std::vector<SbusFrame> frames;
  decoder->feed(bytes.data(), bytes.size(), time_s, &frames);
  return frames;
}

std::vector<std::uint8_t> concat(std::initializer_list<std::vector<std::uint8_t>> parts)
{
  std::vector<std::uint8_t> bytes;
  for (const auto& part : parts)
  {
    bytes.insert(bytes.end(), part.begin(), part.end());
  }
  return bytes;
}

std::vector<std::uint8_t> encoded(const SbusFrame& frame, std::uint8_t end = 0x00)
{
  const SbusBytes bytes = encodeSbusFrame(frame, end);
  return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}
}  // namespace

TEST(SbusFrameFormat, ChannelsArePacked11BitsLsbFirst)
{
  SbusFrame frame;
  frame.channels[0] = 0x001;   // bit 0 of the stream
  frame.channels[1] = 0x001;   // bit 11: byte 2, bit 3
  frame.channels[15] = 0x400;  // bit 175 (last): byte 22, bit 7
  const SbusBytes bytes = encodeSbusFrame(frame);
  EXPECT_EQ(bytes[0], 0x0F);
  EXPECT_EQ(bytes[1], 0x01);
  EXPECT_EQ(bytes[2], 0x08);
  EXPECT_EQ(bytes[22], 0x80);
  EXPECT_EQ(bytes[24], 0x00);

  SbusFrame full;
  full.channels.fill(2047);
  const SbusBytes all_ones = encodeSbusFrame(full);
  for (std::size_t i = 1; i <= 22; ++i)
  {
    EXPECT_EQ(all_ones[i], 0xFF) << "byte " << i;
  }
}

TEST(SbusFrameFormat, FlagsByteCarriesDigitalChannelsFrameLostAndFailsafe)
{
  SbusFrame frame;
  frame.channel_17 = true;
  frame.failsafe = true;
  EXPECT_EQ(encodeSbusFrame(frame)[23], 0x09);
  const SbusBytes bytes = encodeSbusFrame(frame);
  const SbusFrame decoded = unpackSbusFrame(bytes.data());
  EXPECT_TRUE(decoded.channel_17);
  EXPECT_FALSE(decoded.channel_18);
  EXPECT_FALSE(decoded.frame_lost);
  EXPECT_TRUE(decoded.failsafe);
}

TEST(SbusDecoder, FramesSeparatedByGapsAreDecodedExactly)
{
  SbusDecoder decoder;
  std::vector<SbusFrame> frames;
  for (int k = 0; k < 5; ++k)
  {
    const auto bytes = encoded(frameWith(static_cast<std::uint16_t>(100 * k)));
    const std::size_t before = frames.size();
    decoder.feed(bytes.data(), bytes.size(), k * kFramePeriodS, &frames);
    // The first frame after opening is confirmed by the gap after it, the others at once.
    EXPECT_EQ(frames.size(), k == 0 ? 0u : before + (k == 1 ? 2u : 1u)) << "frame " << k;
  }
  ASSERT_EQ(frames.size(), 5u);
  for (int k = 0; k < 5; ++k)
  {
    EXPECT_EQ(frames[k].channels, frameWith(static_cast<std::uint16_t>(100 * k)).channels);
  }
}

TEST(SbusDecoder, AFrameSplitOverSeveralReadsWithoutGapIsDecoded)
{
  SbusDecoder decoder;
  const auto first = encoded(frameWith(1));
  std::vector<SbusFrame> frames;
  decoder.feed(first.data(), first.size(), 0.0, &frames);
  const auto bytes = encoded(frameWith(5));
  decoder.feed(bytes.data(), 10, kFramePeriodS, &frames);
  decoder.feed(bytes.data() + 10, 15, kFramePeriodS + 0.0005, &frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].channels, frameWith(5).channels);
}

TEST(SbusDecoder, Sbus2EndBytesAreAcceptedOnlyWhenConfigured)
{
  SbusDecoder::Config strict;
  strict.accept_sbus2_end_bytes = false;
  SbusDecoder strict_decoder(strict);
  SbusDecoder lenient_decoder;
  std::vector<SbusFrame> strict_frames;
  std::vector<SbusFrame> lenient_frames;
  double time_s = 0.0;
  for (const std::uint8_t end : {0x04, 0x14, 0x24, 0x34})
  {
    for (int repeat = 0; repeat < 2; ++repeat)
    {
      const auto bytes = encoded(frameWith(end), end);
      strict_decoder.feed(bytes.data(), bytes.size(), time_s, &strict_frames);
      lenient_decoder.feed(bytes.data(), bytes.size(), time_s, &lenient_frames);
      time_s += kFramePeriodS;
    }
  }
  EXPECT_TRUE(strict_frames.empty());
  EXPECT_GE(lenient_frames.size(), 7u);  // the last one waits for the next gap
}

TEST(SbusDecoder, ATruncatedFrameFollowedByAGapNeverProducesAFrame)
{
  SbusDecoder decoder;
  const auto frame = encoded(frameWith(300));
  const std::vector<std::uint8_t> truncated(frame.begin(), frame.begin() + 17);
  EXPECT_TRUE(feedAll(&decoder, truncated, 0.0).empty());
  // The next, complete frame after the gap is decoded on its own.
  const auto next = feedAll(&decoder, encoded(frameWith(600)), kFramePeriodS);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].channels, frameWith(600).channels);
  EXPECT_EQ(decoder.stats().truncated_frames, 1u);
}

TEST(SbusDecoder, WithoutTimingATruncatedFrameIsRejectedByStructure)
{
  SbusDecoder::Config config;
  config.inter_frame_gap_s = 0.0;  // all bytes as one burst
  SbusDecoder decoder(config);
  const auto a = encoded(frameWith(11));
  const std::vector<std::uint8_t> truncated(a.begin(), a.begin() + 12);
  const auto stream = concat(
      {a, truncated, encoded(frameWith(22)), encoded(frameWith(33)), encoded(frameWith(44))});

  const auto frames = feedAll(&decoder, stream, 0.0);

  // Without timing, frame 11 at the very start and frame 22 right after the cut cannot be
  // told apart from channel data (nothing confirms them); every frame that comes out is one
  // that was sent, and the stream is in step again by the end.
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames.back().channels, frameWith(44).channels);
  for (const SbusFrame& frame : frames)
  {
    EXPECT_TRUE(
        frame.channels == frameWith(11).channels || frame.channels == frameWith(22).channels ||
        frame.channels == frameWith(33).channels || frame.channels == frameWith(44).channels);
  }
}

TEST(SbusDecoder, CorruptStartOrEndByteDropsThatFrameOnly)
{
  SbusDecoder decoder;
  auto bad_end = encoded(frameWith(1));
  bad_end[24] = 0x55;
  auto bad_start = encoded(frameWith(2));
  bad_start[0] = 0x0E;
  auto bad_flags = encoded(frameWith(3));
  bad_flags[23] = 0x40;
  EXPECT_TRUE(feedAll(&decoder, bad_end, 0.0).empty());
  EXPECT_TRUE(feedAll(&decoder, bad_start, 1 * kFramePeriodS).empty());
  EXPECT_TRUE(feedAll(&decoder, bad_flags, 2 * kFramePeriodS).empty());
  EXPECT_EQ(feedAll(&decoder, encoded(frameWith(4)), 3 * kFramePeriodS).size(), 1u);
}

TEST(SbusDecoder, ResynchronisesOnStartBytePlusGapAfterGarbage)
{
  SbusDecoder decoder;
  // Garbage full of start bytes, then a frame after a gap.
  const std::vector<std::uint8_t> garbage = {0x0F, 0x00, 0x0F, 0x0F, 0x12, 0x0F, 0x00, 0x00,
                                             0x0F, 0x34, 0x0F, 0x04, 0xFF, 0x0F, 0x00};
  EXPECT_TRUE(feedAll(&decoder, garbage, 0.0).empty());
  const auto frames = feedAll(&decoder, encoded(frameWith(700)), kFramePeriodS);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].channels, frameWith(700).channels);
}

TEST(SbusDecoder, AStreamJoinedMidFrameIsNotTrustedUntilTwoFramesAgree)
{
  // Opening the port in the middle of a frame: the first bytes are the tail of a frame, and
  // its channel data holds a 0x0F. With the next frame (all channels 0) the 25 bytes from
  // that 0x0F look like a frame: start byte, flags 0, end byte 0.
  const auto frame = encoded(frameWith(0));
  std::vector<std::uint8_t> tail(frame.begin() + 5, frame.end());
  tail[0] = SbusFrame::kStartByte;
  const SbusFrame zeros;
  const auto next = encoded(zeros);
  std::vector<std::uint8_t> impostor(tail.begin(), tail.end());
  impostor.insert(impostor.end(), next.begin(), next.begin() + 5);
  ASSERT_TRUE(isWellFormedSbusFrame(impostor.data(), true));

  SbusDecoder decoder;
  std::vector<SbusFrame> frames;
  decoder.feed(tail.data(), tail.size(), 0.0, &frames);
  decoder.feed(next.data(), next.size(), 0.001, &frames);  // no gap seen yet
  decoder.feed(next.data(), next.size(), 0.002, &frames);

  // Only the real frames come out.
  ASSERT_FALSE(frames.empty());
  for (const SbusFrame& decoded : frames)
  {
    EXPECT_EQ(decoded.channels, zeros.channels);
  }
}

TEST(ChannelCalibration, MapsMinCentreMaxToMinusOneZeroOne)
{
  ChannelCalibration calibration;
  calibration.min = 200;
  calibration.centre = 1000;
  calibration.max = 1600;  // shorter upper half: an off-centre trim
  EXPECT_DOUBLE_EQ(calibration.normalize(200), -1.0);
  EXPECT_DOUBLE_EQ(calibration.normalize(1000), 0.0);
  EXPECT_DOUBLE_EQ(calibration.normalize(1600), 1.0);
  EXPECT_DOUBLE_EQ(calibration.normalize(600), -0.5);
  EXPECT_DOUBLE_EQ(calibration.normalize(1300), 0.5);
  EXPECT_DOUBLE_EQ(calibration.normalize(0), -1.0);
  EXPECT_DOUBLE_EQ(calibration.normalize(2047), 1.0);
}

TEST(ChannelCalibration, ValidationNamesTheProblem)
{
  EXPECT_EQ(validate(ChannelCalibration()), "");
  ChannelCalibration reversed;
  reversed.min = 1800;
  reversed.max = 200;
  EXPECT_NE(validate(reversed).find("min < centre < max"), std::string::npos);
  ChannelCalibration too_big;
  too_big.max = 3000;
  EXPECT_NE(validate(too_big).find("2047"), std::string::npos);
}

TEST(SbusSource, ChannelsBecomeSticksAndSwitches)
{
  SbusSource::Config config;
  config.device.path = "/nonexistent/tty";
  config.stick_mapping_channel = 7;
  SbusSource source(config);
  SbusFrame frame;
  frame.channels.fill(992);
  frame.channels[0] = 1811;  // aileron full right -> right x
  frame.channels[1] = 172;   // elevator full down -> right y
  frame.channels[4] = 1811;  // enable switch on
  frame.channels[5] = 1811;  // orientation: automatic
  frame.channels[6] = 992;   // mapping switch in the middle: not tunnel
  const auto bytes = encoded(frame);
  // Twice, back to back: the first frame after opening is trusted once the next confirms it.
  source.applyBytes(bytes.data(), bytes.size(), 0.0);
  source.applyBytes(bytes.data(), bytes.size(), 0.0);

  const OperatorInput input = source.input();
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kRightX), 1.0);
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kRightY), -1.0);
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kLeftX), 0.0);
  EXPECT_TRUE(input.enable);
  EXPECT_EQ(input.orientation_mode, OrientationMode::kAutomatic);
  EXPECT_EQ(input.stick_mapping, StickMappingId::kVerticalSurface);
}

std::string healthValue(const LinkHealth& health, const std::string& key)
{
  for (const auto& value : health.values)
    if (value.first == key)
      return value.second;
  return "";
}

TEST(SbusSource, ValuesOutsideTheCalibrationAreInvalidFramesNotFullDeflection)
{
  SbusSource::Config config;
  config.device.path = "/nonexistent/tty";
  SbusSource source(config);
  SbusFrame frame;
  frame.channels.fill(992);
  frame.channels[4] = 1811;  // enable switch on
  double t = 0.0;
  const auto feed = [&source, &t](const SbusFrame& f)
  {
    const auto bytes = encoded(f);
    source.applyBytes(bytes.data(), bytes.size(), t);
    t += kFramePeriodS;
  };
  feed(frame);
  feed(frame);
  ASSERT_TRUE(source.input().enable);

  // Given corrupted values (the 11-bit extremes) on the aileron, with enable still on ...
  for (const std::uint16_t corrupted : {std::uint16_t(2047), std::uint16_t(0)})
  {
    SbusFrame bad = frame;
    bad.channels[0] = corrupted;
    feed(bad);
    feed(bad);
    // ... they are not flown as a full deflection: the last valid frame stays, and ages.
    EXPECT_DOUBLE_EQ(source.input().stick(StickAxis::kRightX), 0.0) << corrupted;
  }
  EXPECT_EQ(healthValue(source.health(t), "out_of_calibration_frames"), "4");
  EXPECT_GE(source.health(t).input_age_s, 3.5 * kFramePeriodS);
  // A stick a little past its calibrated end (a trim) is still a full deflection.
  SbusFrame trimmed = frame;
  trimmed.channels[0] = 1811 + 40;
  feed(trimmed);
  feed(trimmed);
  EXPECT_DOUBLE_EQ(source.input().stick(StickAxis::kRightX), 1.0);
  EXPECT_EQ(healthValue(source.health(t), "out_of_calibration_frames"), "4");
}

TEST(SbusSource, NoFrameYetMeansNotEnabled)
{
  SbusSource::Config config;
  config.device.path = "/nonexistent/tty";
  SbusSource source(config);
  EXPECT_FALSE(source.input().enable);
}

}  // namespace teleop
}  // namespace surface_teleop
