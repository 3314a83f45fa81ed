// The joystick path: js_event records -> events -> normalized operator input.
#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/js_event_parser.h"

#include <gtest/gtest.h>

namespace surface_teleop
{
namespace teleop
{
namespace
{
JsEvent axis(std::uint8_t number, std::int16_t value, bool init = false)
{
  JsEvent event;
  event.type = JsEvent::kTypeAxis | (init ? JsEvent::kTypeInit : 0);
  event.number = number;
  event.value = value;
  return event;
}

JsEvent button(std::uint8_t number, bool pressed, bool init = false)
{
  JsEvent event;
  event.type = JsEvent::kTypeButton | (init ? JsEvent::kTypeInit : 0);
  event.number = number;
  event.value = pressed ? 1 : 0;
  return event;
}

std::vector<std::uint8_t> bytesOf(const std::vector<JsEvent>& events)
{
  std::vector<std::uint8_t> bytes;
  for (const JsEvent& event : events)
  {
    const auto record = encodeJsEvent(event);
    bytes.insert(bytes.end(), record.begin(), record.end());
  }
  return bytes;
}

JoystickSource::Config testConfig()
{
  JoystickSource::Config config;
  config.device.path = "/nonexistent/js";  // the device part is not used by these tests
  return config;
}
}  // namespace

TEST(JsEventParser, RecordsSplitAcrossReadsAreReassembled)
{
  // Given the kernel's records for an axis move and a button press
  JsEvent moved = axis(3, -12345);
  moved.time_ms = 0xA1B2C3D4;
  const std::vector<std::uint8_t> bytes = bytesOf({moved, button(5, true)});

  // When they arrive one byte per read
  JsEventParser parser;
  std::vector<JsEvent> events;
  for (const std::uint8_t byte : bytes)
  {
    parser.feed(&byte, 1, &events);
  }

  // Then both events come out intact, in order
  ASSERT_EQ(events.size(), 2u);
  EXPECT_TRUE(events[0].isAxis());
  EXPECT_EQ(events[0].number, 3);
  EXPECT_EQ(events[0].value, -12345);
  EXPECT_EQ(events[0].time_ms, 0xA1B2C3D4u);
  EXPECT_TRUE(events[1].isButton());
  EXPECT_EQ(events[1].number, 5);
  EXPECT_EQ(events[1].value, 1);
}

TEST(JsEventParser, InitEventsAreRecognised)
{
  JsEventParser parser;
  std::vector<JsEvent> events;
  const auto bytes = bytesOf({axis(0, 100, true), button(2, false, true)});
  parser.feed(bytes.data(), bytes.size(), &events);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_TRUE(events[0].isInit() && events[0].isAxis());
  EXPECT_TRUE(events[1].isInit() && events[1].isButton());
}

TEST(JsEventParser, MalformedRecordsAreDroppedNotGuessed)
{
  JsEvent unknown_type = axis(0, 5);
  unknown_type.type = 0x04;
  JsEvent stray_bit = axis(0, 5);
  stray_bit.type = JsEvent::kTypeAxis | 0x10;
  JsEvent button_value = button(1, true);
  button_value.value = 7;
  const auto bytes = bytesOf({unknown_type, stray_bit, button_value, axis(1, 42)});

  JsEventParser parser;
  std::vector<JsEvent> events;
  parser.feed(bytes.data(), bytes.size(), &events);

  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].value, 42);
  EXPECT_EQ(parser.rejectedRecords(), 3u);
}

TEST(JsEventParser, ResetDropsAPartialRecordOfTheOldStream)
{
  JsEventParser parser;
  std::vector<JsEvent> events;
  const auto old_bytes = bytesOf({axis(0, 1000)});
  parser.feed(old_bytes.data(), 5, &events);  // device unplugged mid-record
  parser.reset();
  const auto new_bytes = bytesOf({axis(1, 2000)});
  parser.feed(new_bytes.data(), new_bytes.size(), &events);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].number, 1);
  EXPECT_EQ(events[0].value, 2000);
}

TEST(JsEventParser, StrayBytesAreResynchronisedInsteadOfMisreadingEverythingAfter)
{
  // Given a stream of axis moves 10 ms apart, with 3 stray bytes after the sixth record ...
  std::vector<JsEvent> sent;
  for (int k = 0; k < 60; ++k)
  {
    JsEvent e = axis(static_cast<std::uint8_t>(k % 6), static_cast<std::int16_t>(100 * k));
    e.time_ms = 5000 + 10 * k;
    sent.push_back(e);
  }
  std::vector<std::uint8_t> bytes = bytesOf(sent);
  bytes.insert(bytes.begin() + 6 * JsEvent::kRecordSize, {0x02, 0x81, 0x7f});

  // ... fed in odd-sized reads,
  JsEventParser parser;
  std::vector<JsEvent> events;
  for (std::size_t offset = 0; offset < bytes.size(); offset += 13)
    parser.feed(&bytes[offset], std::min<std::size_t>(13, bytes.size() - offset), &events);

  // then the parser finds the boundary again: only the records around the stray bytes are
  // lost, every event it yields is one that was sent, and the link understands the rest.
  EXPECT_EQ(parser.resyncs(), 1u);
  EXPECT_FALSE(parser.searching());
  EXPECT_GE(events.size(), sent.size() - JsEventParser::kResyncAfterInvalidRecords - 1);
  std::size_t next = 0;
  for (const JsEvent& e : events)
  {
    while (next < sent.size() && (sent[next].value != e.value || sent[next].time_ms != e.time_ms))
      ++next;
    ASSERT_LT(next, sent.size()) << "an event that was never sent: value " << e.value;
  }
  EXPECT_EQ(events.back().value, sent.back().value);
}

TEST(JoystickSource, AxesAreNormalizedAndReversedPerBinding)
{
  JoystickSource source(testConfig());  // right x = axis 3, right y = axis 4 reversed
  source.applyEvents({axis(3, JsEvent::kAxisMax), axis(4, -JsEvent::kAxisMax), axis(0, -32768)},
                     0.0);
  const OperatorInput input = source.input();
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kRightX), 1.0);
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kRightY), 1.0);  // kernel "up" is negative
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kLeftX), -1.0);  // -32768 clamps to -1
  EXPECT_DOUBLE_EQ(input.stick(StickAxis::kLeftY), 0.0);
}

TEST(JoystickSource, DeadManEnablesOnlyWhileHeld)
{
  JoystickSource source(testConfig());
  source.applyEvents({button(5, true)}, 0.0);
  EXPECT_TRUE(source.input().enable);
  source.applyEvents({button(5, false)}, 0.1);
  EXPECT_FALSE(source.input().enable);
}

TEST(JoystickSource, EnableCanBeAToggle)
{
  JoystickSource::Config config = testConfig();
  config.enable_toggles = true;
  JoystickSource source(config);
  source.applyEvents({button(5, true), button(5, false)}, 0.0);
  EXPECT_TRUE(source.input().enable);
  source.applyEvents({button(5, true), button(5, false)}, 0.1);
  EXPECT_FALSE(source.input().enable);
}

TEST(JoystickSource, ModeButtonsToggleOnPressButNotOnTheInitialReport)
{
  JoystickSource source(testConfig());
  // A mode button held while the stick is plugged in reports "pressed" with INIT: no switch.
  source.applyEvents({button(0, true, true), button(3, false, true)}, 0.0);
  EXPECT_EQ(source.input().orientation_mode, OrientationMode::kAbsolute);
  source.applyEvents({button(0, false)}, 0.1);
  source.applyEvents({button(0, true), button(0, false)}, 0.2);
  EXPECT_EQ(source.input().orientation_mode, OrientationMode::kAutomatic);
  source.applyEvents({button(3, true), button(3, false)}, 0.3);
  EXPECT_EQ(source.input().stick_mapping, StickMappingId::kTunnel);
  source.applyEvents({button(3, true), button(3, false)}, 0.4);
  EXPECT_EQ(source.input().stick_mapping, StickMappingId::kVerticalSurface);
}

TEST(JoystickSource, InitialModesComeFromTheConfig)
{
  JoystickSource::Config config = testConfig();
  config.initial.stick_mapping = StickMappingId::kTunnel;
  config.initial.orientation_mode = OrientationMode::kAutomatic;
  JoystickSource source(config);
  EXPECT_EQ(source.input().stick_mapping, StickMappingId::kTunnel);
  EXPECT_EQ(source.input().orientation_mode, OrientationMode::kAutomatic);
}

}  // namespace teleop
}  // namespace surface_teleop
