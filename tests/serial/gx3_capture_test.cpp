// Every command DUNE wrote in captures/ahrs.txt gets the right reply: E9 and E5/E4 as the
// spec gives them, nothing for FE, a whole 79-byte frame of the world's physics for CC.
#include <gtest/gtest.h>

#include "gx3_dune_decoder.h"
#include "keller_ahrs_harness.h"
#include "microstrain_3dm_gx3_twin.h"

namespace lauv::test {
namespace {

struct Replay {
  std::size_t replies = 0, silent = 0, same_as_stand_in = 0, compared = 0;
};

// Feeds one section's commands; `expect` says what each must get back.
Replay replay(const std::vector<CaptureLine>& lines, char section, shim::Microstrain3dmGx3Twin& twin, SerialWorld& world,
              RecordingSink& sink, bool reopen_after_reset, double boot_time_s) {
  Replay r;
  double reset_at = -1e9;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const CaptureLine& l = lines[i];
    if (l.section != section || !l.from_driver) continue;
    world.truth.time_s = l.t_rel_s;
    const Bytes out = exchange(twin, world, sink, l.bytes, l.t_rel_s, 0.005);
    const std::uint8_t command = l.bytes[0];
    if (command == shim::gx3::kSoftReset) {
      EXPECT_TRUE(out.empty());
      reset_at = l.t_rel_s;
      if (reopen_after_reset) twin.on_port_reopened(l.t_rel_s + 0.0003);  // DUNE closes and reopens the port
      ++r.silent;
      continue;
    }
    if (l.t_rel_s < reset_at + boot_time_s) {  // rebooting: nothing at all
      EXPECT_TRUE(out.empty()) << l.t_rel_s;
      ++r.silent;
      continue;
    }
    ++r.replies;
    EXPECT_EQ(out.size(), gx3_reply_bytes(command)) << l.t_rel_s << " " << hex_of(l.bytes);
    EXPECT_TRUE(shim::gx3_checksum_ok(out.data(), out.size()));
    if (command == shim::gx3::kFirmwareVersion) {
      EXPECT_EQ(out, hex("E9 00 00 04 6A 01 57"));
    }
    if (command == shim::gx3::kReadEeprom) {
      EXPECT_EQ(out, shim::gx3_eeprom_reply(0xE5, twin.eeprom_word(static_cast<std::uint16_t>(l.bytes[2] << 8 | l.bytes[3]))));
    }
    if (command == shim::gx3::kWriteEeprom) {
      EXPECT_EQ(out, shim::gx3_eeprom_reply(0xE4, static_cast<std::uint16_t>(l.bytes[6] << 8 | l.bytes[7])));
      EXPECT_EQ(twin.eeprom_word(static_cast<std::uint16_t>(l.bytes[4] << 8 | l.bytes[5])), l.bytes[6] << 8 | l.bytes[7]);
    }
    if (command == shim::gx3::kAccelRateMagOrientation) {
      const auto s = dune_decode_cc(out);
      EXPECT_TRUE(s.has_value());
      if (s) {
        EXPECT_NEAR(s->phi_rad, world.truth.euler.phi_rad, 1e-6);
        EXPECT_NEAR(s->theta_rad, world.truth.euler.theta_rad, 1e-6);
        // What it tells a live view: the attitude DUNE decodes from this reply, in degrees.
        EXPECT_NEAR(sink.measurements.at("ahrs/roll_deg"), s->phi_rad * 180 / M_PI, 1e-4);
        EXPECT_NEAR(sink.measurements.at("ahrs/pitch_deg"), s->theta_rad * 180 / M_PI, 1e-4);
        EXPECT_NEAR(s->acceleration_m_s2[2], -world.environment.gravity_m_s2 * std::cos(world.truth.euler.phi_rad) * std::cos(world.truth.euler.theta_rad),
                    1e-5);
      }
    }
    // The stand-in is not authoritative; where the spec agrees (EEPROM traffic) the bytes match.
    if ((command == shim::gx3::kReadEeprom || command == shim::gx3::kWriteEeprom) && i + 1 < lines.size() &&
        !lines[i + 1].from_driver) {
      ++r.compared;
      r.same_as_stand_in += lines[i + 1].bytes == out ? 1 : 0;
    }
  }
  return r;
}

TEST(Gx3Capture, SectionAEveryE9IsAnsweredWhole) {
  const auto lines = load_capture("ahrs");
  SerialWorld world;
  RecordingSink sink;
  shim::Microstrain3dmGx3Twin twin({}, {}, world.environment, 1, &sink);
  twin.set_output(&sink);
  const Replay r = replay(lines, 'A', twin, world, sink, true, 0.5);
  EXPECT_EQ(r.replies, 15u);
}

TEST(Gx3Capture, SectionsBAndCWithAnInstantReboot) {
  const auto lines = load_capture("ahrs");
  SerialWorld world;
  world.set_attitude(0.05, -0.03, 1.0);
  RecordingSink sink;
  shim::Microstrain3dmGx3Params instant;
  instant.boot_time_s = 0.0;
  shim::Microstrain3dmGx3Twin twin(instant, {}, world.environment, 1, &sink);
  twin.set_output(&sink);
  const Replay b = replay(lines, 'B', twin, world, sink, true, 0.0);
  EXPECT_EQ(b.silent, 1u);  // only the soft reset
  EXPECT_EQ(b.replies, 20u);  // E9, 6 E5, 6 E4, 7 CC
  EXPECT_EQ(b.compared, 12u);
  EXPECT_EQ(b.same_as_stand_in, 12u);
  // The hard-iron words DUNE wrote are kept.
  EXPECT_EQ(twin.eeprom_word(0x0400), 0xA7B9);
  EXPECT_EQ(twin.eeprom_word(0x0402), 0xBD2B);
  EXPECT_EQ(twin.eeprom_word(0x0406), 0x3D01);
  world.set_attitude(0.01, 0.02, -2.0);
  const Replay c = replay(lines, 'C', twin, world, sink, true, 0.0);
  EXPECT_EQ(c.replies, 30u);
  EXPECT_EQ(c.silent, 0u);
}

TEST(Gx3Capture, SectionBWithTheDefaultBootTimeStaysSilentAfterTheReset) {
  const auto lines = load_capture("ahrs");
  SerialWorld world;
  RecordingSink sink;
  shim::Microstrain3dmGx3Twin twin({}, {}, world.environment, 1, &sink);  // 0.5 s reboot
  const Replay b = replay(lines, 'B', twin, world, sink, true, 0.5);
  EXPECT_EQ(b.replies, 13u);  // E9 and the twelve EEPROM exchanges
  EXPECT_EQ(b.silent, 8u);    // the reset and the seven polls during the reboot
  // Polls after the reboot (section C) are answered.
  const Replay c = replay(lines, 'C', twin, world, sink, true, 0.5);
  EXPECT_EQ(c.replies, 30u);
}

}  // namespace
}  // namespace lauv::test
