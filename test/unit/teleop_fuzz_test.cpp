// Long randomised test of the two parsers: random bytes, in random read sizes and with random
// pauses, must never crash them, and must never yield a command unless the bytes happen to
// contain a structurally valid record or frame at that very place.
#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/js_event_parser.h"
#include "surface_teleop/teleop/link_health.h"
#include "surface_teleop/teleop/sbus_decoder.h"

#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <random>

namespace surface_teleop
{
namespace teleop
{
namespace
{
constexpr int kStreams = 10000;
constexpr std::size_t kStreamBytes = 3000;

// Random bytes biased towards the protocol's special values, so that near-misses (start
// bytes, end bytes, valid type bytes) are common.
std::vector<std::uint8_t> randomBytes(std::mt19937* rng, std::size_t count,
                                      const std::vector<std::uint8_t>& special)
{
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> pick(0, 3);
  std::uniform_int_distribution<std::size_t> which(0, special.size() - 1);
  std::vector<std::uint8_t> bytes(count);
  for (auto& b : bytes)
  {
    b = pick(*rng) == 0 ? special[which(*rng)] : static_cast<std::uint8_t>(byte(*rng));
  }
  return bytes;
}

bool containsWellFormedFrameEqualTo(const std::vector<std::uint8_t>& stream, const SbusFrame& frame)
{
  if (stream.size() < SbusFrame::kSize)
  {
    return false;
  }
  for (std::size_t i = 0; i + SbusFrame::kSize <= stream.size(); ++i)
  {
    if (isWellFormedSbusFrame(&stream[i], true))
    {
      const SbusFrame candidate = unpackSbusFrame(&stream[i]);
      if (candidate.channels == frame.channels && candidate.failsafe == frame.failsafe &&
          candidate.frame_lost == frame.frame_lost && candidate.channel_17 == frame.channel_17 &&
          candidate.channel_18 == frame.channel_18)
      {
        return true;
      }
    }
  }
  return false;
}
}  // namespace

TEST(SbusFuzz, RandomBytesOnlyEverYieldFramesThatAreReallyInTheStream)
{
  std::mt19937 rng(20200908);
  std::uniform_int_distribution<std::size_t> chunk(1, 60);
  std::uniform_real_distribution<double> pause(0.0, 0.006);
  std::size_t frames_found = 0;
  for (int stream_index = 0; stream_index < kStreams; ++stream_index)
  {
    const auto stream = randomBytes(&rng, kStreamBytes, {0x0F, 0x00, 0x04, 0x14, 0x24, 0x34});
    SbusDecoder decoder;
    SbusSource::Config config;
    config.device.path = "/nonexistent";
    SbusSource source(config);
    StickMapper mapper;
    const LinkSupervisor supervisor;
    double time_s = 0.0;
    for (std::size_t offset = 0; offset < stream.size();)
    {
      const std::size_t size = std::min(chunk(rng), stream.size() - offset);
      time_s += pause(rng);
      std::vector<SbusFrame> frames;
      decoder.feed(&stream[offset], size, time_s, &frames);
      for (const SbusFrame& frame : frames)
      {
        ASSERT_TRUE(containsWellFormedFrameEqualTo(stream, frame));
        for (const std::uint16_t channel : frame.channels)
        {
          ASSERT_LE(channel, SbusFrame::kChannelMax);
        }
      }
      frames_found += frames.size();

      source.applyBytes(&stream[offset], size, time_s);
      const auto command = mapper.map(source.input());
      ASSERT_TRUE(std::isfinite(command.v_tangential_2_mps) &&
                  std::abs(command.v_tangential_2_mps) <= 0.5);
      ASSERT_TRUE(std::isfinite(command.v_tangential_3_mps) &&
                  std::abs(command.v_tangential_3_mps) <= 0.5);
      ASSERT_TRUE(std::isfinite(command.yaw_rate_radps) && std::abs(command.yaw_rate_radps) <= 0.5);
      offset += size;
    }
    // The device part is absent, so whatever the bytes, nothing is ever enabled.
    ASSERT_FALSE(
        supervisor.supervise(mapper.map(source.input()), source.health(time_s)).first.enable);
  }
  // With this bias some frames do form by chance, so the check above is not vacuous.
  EXPECT_GT(frames_found, 0u);
}

TEST(SbusFuzz, FramesBetweenGarbageAreAllRecoveredWhenGapsSeparateThem)
{
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> channel(0, 2047);
  std::uniform_int_distribution<std::size_t> garbage_size(0, 80);
  std::uniform_int_distribution<int> coin(0, 1);
  for (int stream_index = 0; stream_index < kStreams / 10; ++stream_index)
  {
    SbusDecoder decoder;
    std::vector<SbusFrame> sent;
    std::vector<SbusFrame> received;
    double time_s = 0.0;
    for (int k = 0; k < 50; ++k)
    {
      // Garbage (a glitch on the line), then the line is quiet, then one real frame.
      const auto garbage = randomBytes(&rng, garbage_size(rng), {0x0F, 0x00});
      time_s += 0.007;
      decoder.feed(garbage.data(), garbage.size(), time_s, &received);
      SbusFrame frame;
      for (auto& value : frame.channels)
      {
        value = static_cast<std::uint16_t>(channel(rng));
      }
      frame.failsafe = coin(rng) == 1;
      const SbusBytes bytes = encodeSbusFrame(frame);
      time_s += 0.007;
      // The frame may come in two reads, back to back.
      const std::size_t split = 1 + garbage.size() % 24;
      decoder.feed(bytes.data(), split, time_s, &received);
      decoder.feed(bytes.data() + split, SbusFrame::kSize - split, time_s + 0.0005, &received);
      sent.push_back(frame);
    }
    // The line goes quiet after the last frame.
    const std::uint8_t idle = 0xFF;
    decoder.feed(&idle, 1, time_s + 0.007, &received);

    // Every frame sent comes out, in order (chance frames in the garbage may come out too).
    std::size_t next = 0;
    for (const SbusFrame& frame : received)
    {
      if (next < sent.size() && frame.channels == sent[next].channels &&
          frame.failsafe == sent[next].failsafe)
      {
        ++next;
      }
    }
    ASSERT_EQ(next, sent.size()) << "stream " << stream_index << ": frame " << next << " lost";
  }
}

TEST(JsFuzz, RandomBytesOnlyEverYieldValidRecordsMadeOfTheStreamsBytes)
{
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> chunk(1, 40);
  std::size_t events_found = 0;
  for (int stream_index = 0; stream_index < kStreams; ++stream_index)
  {
    const auto stream = randomBytes(&rng, kStreamBytes, {0x01, 0x02, 0x81, 0x82, 0x00, 0xFF});
    JsEventParser parser;
    JoystickSource::Config config;
    config.device.path = "/nonexistent";
    JoystickSource source(config);
    std::vector<JsEvent> events;
    for (std::size_t offset = 0; offset < stream.size();)
    {
      const std::size_t size = std::min(chunk(rng), stream.size() - offset);
      std::vector<JsEvent> chunk_events;
      parser.feed(&stream[offset], size, &chunk_events);
      source.applyEvents(chunk_events, 0.0);
      for (const double stick : source.input().sticks)
      {
        ASSERT_TRUE(stick >= -1.0 && stick <= 1.0);
      }
      events.insert(events.end(), chunk_events.begin(), chunk_events.end());
      offset += size;
    }
    // Every event is a valid record made of 8 consecutive bytes of the stream, in order and
    // without overlap (after stray bytes the parser searches byte by byte for a boundary).
    std::size_t record = 0;
    for (const JsEvent& event : events)
    {
      ASSERT_TRUE(event.isAxis() || event.isButton());
      ASSERT_TRUE(!event.isButton() || event.value == 0 || event.value == 1);
      const auto bytes = encodeJsEvent(event);
      while (record + JsEvent::kRecordSize <= stream.size() &&
             !std::equal(bytes.begin(), bytes.end(), stream.begin() + record))
      {
        ++record;
      }
      ASSERT_LE(record + JsEvent::kRecordSize, stream.size()) << "event not made of stream bytes";
      record += JsEvent::kRecordSize;
    }
    events_found += events.size();
  }
  EXPECT_GT(events_found, 0u);
}

}  // namespace teleop
}  // namespace surface_teleop
