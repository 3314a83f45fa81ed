// The command link's authentication: HMAC-SHA256 against RFC 4231, the key file's checks, and
// what an attacker on the network can try (forge, tamper, replay, reorder, another key).
#include "surface_teleop/teleop/command_auth.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace surface_teleop
{
namespace teleop
{
namespace
{
Bytes text(const std::string& s)
{
  return Bytes(s.begin(), s.end());
}

std::string hex(const Tag& tag)
{
  static const char digits[] = "0123456789abcdef";
  std::string out;
  for (std::uint8_t b : tag)
  {
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

TEST(HmacSha256, MatchesRfc4231TestVectors)
{
  // RFC 4231 section 4: test cases 1, 2, 3, 6 and 7 (5 is a truncated output).
  EXPECT_EQ(hex(hmacSha256(Bytes(20, 0x0b), text("Hi There"))),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  EXPECT_EQ(hex(hmacSha256(text("Jefe"), text("what do ya want for nothing?"))),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  EXPECT_EQ(hex(hmacSha256(Bytes(20, 0xaa), Bytes(50, 0xdd))),
            "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  EXPECT_EQ(hex(hmacSha256(Bytes(131, 0xaa),
                           text("Test Using Larger Than Block-Size Key - Hash Key First"))),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  EXPECT_EQ(hex(hmacSha256(Bytes(131, 0xaa),
                           text("This is a test using a larger than block-size key and a larger "
                                "than block-size data. The key needs to be hashed before being "
                                "used by the HMAC algorithm."))),
            "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

class TempDir
{
public:
  TempDir()
  {
    char pattern[] = "/tmp/command_auth_test_XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir()
  {
    std::system(("rm -rf " + path_).c_str());
  }
  std::string file(const std::string& name, const std::string& content, mode_t mode) const
  {
    const std::string path = path_ + "/" + name;
    std::ofstream(path) << content;
    ::chmod(path.c_str(), mode);
    return path;
  }
  std::string path(const std::string& name) const
  {
    return path_ + "/" + name;
  }

private:
  std::string path_;
};

const std::string kSecret1(64, 'a');  // 32 bytes of 0xaa
const std::string kSecret2 = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

TEST(KeyRing, LoadsAnOwnerOnlyFileAndRefusesEverythingElse)
{
  TempDir dir;
  std::string reason;
  KeyRing ring;
  const std::string good = "# ground station\n1 " + kSecret1 + "\n2 " + kSecret2 + "  # panel\n";
  ASSERT_TRUE(ring.load(dir.file("good.key", good, 0600), &reason)) << reason;
  EXPECT_EQ(ring.size(), 2u);
  EXPECT_TRUE(ring.has(1));
  EXPECT_TRUE(ring.has(2));
  EXPECT_FALSE(ring.has(3));

  EXPECT_FALSE(ring.load(dir.path("missing.key"), &reason));
  EXPECT_NE(reason.find("missing.key"), std::string::npos) << reason;
  EXPECT_EQ(ring.size(), 0u);
  EXPECT_FALSE(ring.load(dir.file("world.key", good, 0644), &reason));
  EXPECT_NE(reason.find("accessible to others"), std::string::npos) << reason;
  EXPECT_FALSE(ring.load(dir.file("group.key", good, 0640), &reason));
  EXPECT_FALSE(ring.load(dir.file("short.key", "1 00112233\n", 0600), &reason));
  EXPECT_NE(reason.find("at least 32"), std::string::npos) << reason;
  EXPECT_FALSE(ring.load(dir.file("hex.key", "1 " + std::string(64, 'g') + "\n", 0600), &reason));
  EXPECT_FALSE(ring.load(dir.file("id.key", "-1 " + kSecret1 + "\n", 0600), &reason));
  EXPECT_FALSE(ring.load(dir.file("twice.key", good + "1 " + kSecret2 + "\n", 0600), &reason));
  EXPECT_NE(reason.find("twice"), std::string::npos) << reason;
  EXPECT_FALSE(ring.load(dir.file("empty.key", "# nothing\n", 0600), &reason));
}

struct Link
{
  TempDir dir;
  KeyRing ring;
  Link()
  {
    std::string reason;
    EXPECT_TRUE(
        ring.load(dir.file("link.key", "1 " + kSecret1 + "\n2 " + kSecret2 + "\n", 0600), &reason))
        << reason;
  }
  Signer signer(std::uint32_t key_id, const std::string& counter_name)
  {
    Signer s;
    std::string reason;
    EXPECT_TRUE(s.open(ring, key_id, dir.path(counter_name), &reason)) << reason;
    return s;
  }
};

Bytes command(double v2, std::uint32_t sequence)
{
  CommandContent c;
  c.stamp_sec = 100;
  c.sequence = sequence;
  c.v_tangential_2 = v2;
  c.enable = true;
  return encode(c);
}

Signature signedBy(Signer* signer, Channel channel, const Bytes& content)
{
  Signature s;
  std::string reason;
  EXPECT_TRUE(signer->sign(channel, content, &s, &reason)) << reason;
  return s;
}

TEST(Verifier, AcceptsTheOperatorAndRefusesForgedTamperedAndUnknownKeys)
{
  Link link;
  Signer operator_signer = link.signer(1, "operator.counter");
  Verifier verifier(link.ring);

  const Bytes content = command(0.3, 1);
  const Signature good = signedBy(&operator_signer, Channel::kCommand, content);
  EXPECT_EQ(verifier.verify(Channel::kCommand, content, good), Refusal::kNone);

  // Given a valid signature, when one bit of the content changes, then the tag does not match.
  const Bytes tampered = command(0.5, 2);
  Signature next = signedBy(&operator_signer, Channel::kCommand, command(0.3, 2));
  EXPECT_EQ(verifier.verify(Channel::kCommand, tampered, next), Refusal::kBadTag);
  // ... nor with a tag that is all zero, nor on the other channel.
  Signature zero = next;
  zero.tag.fill(0);
  EXPECT_EQ(verifier.verify(Channel::kCommand, command(0.3, 2), zero), Refusal::kBadTag);
  EXPECT_EQ(verifier.verify(Channel::kAction, command(0.3, 2), next), Refusal::kBadTag);
  // A forged counter far ahead does not raise the counter: the operator keeps control.
  Signature ahead = next;
  ahead.counter = 1u << 30;
  EXPECT_EQ(verifier.verify(Channel::kCommand, command(0.3, 2), ahead), Refusal::kBadTag);
  EXPECT_EQ(verifier.verify(Channel::kCommand, command(0.3, 2), next), Refusal::kNone);

  // A key signed by a secret the controller does not know, under an id it does not know.
  KeyRing attacker_ring;
  std::string reason;
  TempDir other;
  ASSERT_TRUE(attacker_ring.load(other.file("a.key", "7 " + kSecret2 + "\n", 0600), &reason));
  Signer attacker;
  ASSERT_TRUE(attacker.open(attacker_ring, 7, other.path("a.counter"), &reason));
  EXPECT_EQ(
      verifier.verify(Channel::kCommand, content, signedBy(&attacker, Channel::kCommand, content)),
      Refusal::kUnknownKey);

  EXPECT_EQ(verifier.refusedCount(Refusal::kBadTag), 4u);
  EXPECT_EQ(verifier.refusedCount(Refusal::kUnknownKey), 1u);
  EXPECT_EQ(verifier.refusedCount(Refusal::kReplay), 0u);
}

TEST(Verifier, RefusesReplayedAndReorderedCommandsPerKeyAndChannel)
{
  Link link;
  Signer ground = link.signer(1, "ground.counter");
  Signer panel = link.signer(2, "panel.counter");
  Verifier verifier(link.ring);

  const Bytes c1 = command(0.1, 1), c2 = command(0.2, 2), c3 = command(0.3, 3);
  const Signature s1 = signedBy(&ground, Channel::kCommand, c1);
  const Signature s2 = signedBy(&ground, Channel::kCommand, c2);
  const Signature s3 = signedBy(&ground, Channel::kCommand, c3);
  EXPECT_EQ(verifier.verify(Channel::kCommand, c1, s1), Refusal::kNone);
  EXPECT_EQ(verifier.verify(Channel::kCommand, c3, s3), Refusal::kNone);
  EXPECT_EQ(verifier.verify(Channel::kCommand, c2, s2), Refusal::kReplay);  // reordered
  EXPECT_EQ(verifier.verify(Channel::kCommand, c3, s3), Refusal::kReplay);  // replayed
  EXPECT_EQ(verifier.verify(Channel::kCommand, c1, s1), Refusal::kReplay);
  EXPECT_EQ(verifier.refusedCount(Refusal::kReplay), 3u);

  // Another key, and the other channel of the same key, have counters of their own.
  const Signature p1 = signedBy(&panel, Channel::kCommand, c1);
  EXPECT_EQ(verifier.verify(Channel::kCommand, c1, p1), Refusal::kNone);
  const Signature a1 = signedBy(&ground, Channel::kAction, c1);
  EXPECT_EQ(verifier.verify(Channel::kAction, c1, a1), Refusal::kNone);
}

TEST(Signer, CounterKeepsIncreasingAcrossARestartOfTheSender)
{
  Link link;
  Verifier verifier(link.ring);
  std::uint64_t last = 0;
  for (int run = 0; run < 3; ++run)
  {
    // Each run is a restart of the ground station: a new Signer on the same counter file.
    Signer ground = link.signer(1, "ground.counter");
    for (int i = 0; i < 1500; ++i)  // more than one reserved block
    {
      const Bytes c = command(0.1, static_cast<std::uint32_t>(i));
      const Signature s = signedBy(&ground, Channel::kCommand, c);
      ASSERT_GT(s.counter, last);
      last = s.counter;
      ASSERT_EQ(verifier.verify(Channel::kCommand, c, s), Refusal::kNone) << "run " << run;
    }
  }
  EXPECT_EQ(verifier.refusedCount(Refusal::kReplay), 0u);
}

TEST(Signer, RefusesAnUnknownKeyIdAndAMalformedCounterFile)
{
  Link link;
  Signer signer;
  std::string reason;
  EXPECT_FALSE(signer.open(link.ring, 9, link.dir.path("c"), &reason));
  EXPECT_NE(reason.find("key id 9"), std::string::npos) << reason;
  EXPECT_FALSE(signer.open(link.ring, 1, link.dir.file("bad.counter", "twelve\n", 0600), &reason));
  EXPECT_NE(reason.find("malformed"), std::string::npos) << reason;
}

}  // namespace
}  // namespace teleop
}  // namespace surface_teleop
