// Authenticated commands (host/auth): key files (keygen never overwrites, mode 0600; wrong size or a
// mode more open than 0640 refused) and each check of the verifier, on real signed datagrams: a
// good command passes once, and each way of getting it wrong fails with its own check named.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"

namespace cdpr::host::auth {
namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/cdpr-auth-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

cdpr::command_t a_move() {
  cdpr::command_t c{};
  c.command = cdpr::command_t::MOVE;
  const double goal[6] = {1.82, 0.55, -0.37, 0.38, -0.25, 0.0};
  for (int k = 0; k < 6; ++k) c.goal[k] = goal[k];
  c.law = "std-long";
  c.T = 2.0;
  return c;
}

Key a_key(unsigned char fill) {
  Key k;
  for (auto& b : k.bytes) b = fill++;
  k.id = key_id(k.bytes);
  return k;
}

const std::string kChannel = "CDPR_COMMAND";

TEST(KeyFile, KeygenWritesThirtyTwoRandomBytesMode0600AndNeverOverwrites) {
  TempDir dir;
  const std::string path = dir.path + "/operator.key";
  const auto a = write_new_key(path);
  ASSERT_TRUE(a.ok()) << a.error().message;
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 32);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  const auto again = write_new_key(path);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("never overwritten"), std::string::npos) << again.error().message;
  const auto loaded = load_key(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->bytes, a->bytes);  // the file is what was written, unchanged by the refusal
  EXPECT_EQ(loaded->id, a->id);
  const auto b = write_new_key(dir.path + "/second.key");
  ASSERT_TRUE(b.ok());
  EXPECT_NE(b->bytes, a->bytes);  // random, not a constant
  EXPECT_NE(b->id, a->id);
  // A symbolic link is not followed (not even a dangling one).
  ASSERT_EQ(symlink((dir.path + "/elsewhere").c_str(), (dir.path + "/link.key").c_str()), 0);
  EXPECT_FALSE(write_new_key(dir.path + "/link.key").ok());
  EXPECT_NE(access((dir.path + "/elsewhere").c_str(), F_OK), 0);
}

TEST(KeyFile, WrongSizeOrAModeMoreOpenThan0640IsRefused) {
  TempDir dir;
  const std::string path = dir.path + "/k";
  ASSERT_TRUE(write_new_key(path).ok());
  ASSERT_EQ(chmod(path.c_str(), 0640), 0);
  EXPECT_TRUE(load_key(path).ok());
  for (unsigned mode : {0644u, 0660u, 0604u, 0741u}) {
    ASSERT_EQ(chmod(path.c_str(), mode), 0);
    const auto k = load_key(path);
    ASSERT_FALSE(k.ok()) << std::oct << mode;
    EXPECT_NE(k.error().message.find("at most 0640"), std::string::npos) << k.error().message;
  }
  for (int size : {0, 31, 33, 64}) {
    const std::string p = dir.path + "/s" + std::to_string(size);
    { std::ofstream(p) << std::string(static_cast<std::size_t>(size), 'k'); }
    ASSERT_EQ(chmod(p.c_str(), 0600), 0);
    const auto k = load_key(p);
    ASSERT_FALSE(k.ok()) << size;
    EXPECT_NE(k.error().message.find("exactly 32"), std::string::npos) << k.error().message;
  }
  EXPECT_FALSE(load_key(dir.path + "/missing").ok());
  EXPECT_FALSE(load_key(dir.path).ok());  // a directory
}

struct Rig {
  Key key = a_key(1);
  Verifier verifier{kChannel};
  std::int64_t counter = 100;
  Rig() { EXPECT_FALSE(verifier.add_key(key)); }
  std::vector<std::uint8_t> signed_move(const std::string& channel = kChannel) {
    cdpr::command_t c = a_move();
    return sign(key, channel, ++counter, verifier.nonce(), c);
  }
  Check check(const std::vector<std::uint8_t>& d) { return verifier.verify(d.data(), static_cast<int>(d.size())); }
};

TEST(Verifier, ASignedCommandPassesOnceAndItsReplayIsARepeatedCounter) {
  Rig r;
  const auto d = r.signed_move();
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(r.check(d), Check::kOk);
  EXPECT_EQ(r.check(d), Check::kReplayedCounter);   // the same nonce and counter
  EXPECT_EQ(r.check(r.signed_move()), Check::kOk);  // the next counter
  EXPECT_EQ(r.verifier.count(Check::kOk), 2u);
  EXPECT_EQ(r.verifier.count(Check::kReplayedCounter), 1u);
  // A lower counter with the same nonce is a replay too, even if never seen.
  cdpr::command_t c = a_move();
  const auto older = sign(r.key, kChannel, 50, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(older), Check::kReplayedCounter);
}

TEST(Verifier, TheNonceIsAcceptedCurrentOrPreviousOnlyAndAfterARestartNever) {
  Rig r;
  const auto d = r.signed_move();
  const auto kept = d;
  r.verifier.rotate();  // one second later: the command's nonce is the previous one
  EXPECT_EQ(r.check(d), Check::kOk);
  EXPECT_EQ(r.check(d), Check::kReplayedCounter);
  r.verifier.rotate();  // two seconds: stale
  EXPECT_EQ(r.check(kept), Check::kStaleNonce);
  // A restart: a new verifier with the same key has never seen the nonce (no state kept).
  Verifier restarted(kChannel);
  ASSERT_FALSE(restarted.add_key(r.key));
  EXPECT_NE(restarted.nonce(), r.verifier.nonce());
  EXPECT_EQ(restarted.verify(kept.data(), static_cast<int>(kept.size())), Check::kStaleNonce);
  cdpr::command_t c = a_move();
  const auto fresh = sign(r.key, kChannel, 1, restarted.nonce(), c);
  EXPECT_EQ(restarted.verify(fresh.data(), static_cast<int>(fresh.size())), Check::kOk);
  // A counter only has to increase per nonce: a sender whose clock went back is not locked out.
  restarted.rotate();
  const auto later = sign(r.key, kChannel, 0, restarted.nonce(), c);
  EXPECT_EQ(restarted.verify(later.data(), static_cast<int>(later.size())), Check::kOk);
}

TEST(Verifier, AForgedOrAlteredCommandOrAnotherKeyIsABadMac) {
  Rig r;
  auto d = r.signed_move();
  d[8 + 8 + 1 + 3] ^= 0x01;  // a bit of the goal
  EXPECT_EQ(r.check(d), Check::kBadMac);
  // The same sender id with another key's MAC (a forger who knows the id, not the key).
  Key forger = a_key(7);
  forger.id = r.key.id;
  cdpr::command_t c = a_move();
  const auto forged = sign(forger, kChannel, 1000, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(forged), Check::kBadMac);
  EXPECT_EQ(r.verifier.count(Check::kBadMac), 2u);
  // And nothing was accepted, so the right command still passes.
  EXPECT_EQ(r.check(r.signed_move()), Check::kOk);
}

TEST(Verifier, AnUnknownSenderOrAnUnauthenticatedCommandIsRefusedAsSuch) {
  Rig r;
  const Key other = a_key(9);
  cdpr::command_t c = a_move();
  const auto d = sign(other, kChannel, 1, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(d), Check::kUnknownSender);
  cdpr::command_t plain = a_move();  // as an old cdpr-command (or an attacker without a key) sends it
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(plain.getEncodedSize()));
  plain.encode(buf.data(), 0, static_cast<int>(buf.size()));
  EXPECT_EQ(r.check(buf), Check::kUnknownSender);
  Verifier nobody(kChannel);  // no key at all: everything is refused
  const auto good = r.signed_move();
  EXPECT_EQ(nobody.verify(good.data(), static_cast<int>(good.size())), Check::kUnknownSender);
}

TEST(Verifier, AShortMacOrADatagramCutInsideItIsATruncatedMac) {
  Rig r;
  auto d = r.signed_move();
  const Layout l = command_layout(d.data(), static_cast<int>(d.size()));
  ASSERT_TRUE(l.ok);
  ASSERT_EQ(l.end, static_cast<int>(d.size()));
  for (int cut : {1, 16, 31}) {
    std::vector<std::uint8_t> shorter(d.begin(), d.end() - cut);
    EXPECT_EQ(r.check(shorter), Check::kTruncatedMac) << cut;
  }
  auto claimed = d;
  claimed[static_cast<std::size_t>(l.mac_length)] = 16;  // says 16 bytes of MAC
  EXPECT_EQ(r.check(claimed), Check::kTruncatedMac);
  std::vector<std::uint8_t> no_tail(d.begin(), d.begin() + l.sender - 1);  // cut before the sender
  EXPECT_EQ(r.check(no_tail), Check::kMalformed);
  auto longer = d;
  longer.push_back(0);
  EXPECT_EQ(r.check(longer), Check::kMalformed);
  EXPECT_EQ(r.check(d), Check::kOk);  // the intact one still passes
}

TEST(Verifier, ACommandForTheOtherPrefixIsTheWrongChannel) {
  Rig r;
  const auto for_sim = r.signed_move("CDPR_SIM_COMMAND");
  EXPECT_EQ(r.check(for_sim), Check::kWrongChannel);
  Verifier sim("CDPR_SIM_COMMAND");
  ASSERT_FALSE(sim.add_key(r.key));
  cdpr::command_t c = a_move();
  const auto for_hw = sign(r.key, "CDPR_COMMAND", 5, sim.nonce(), c);
  EXPECT_EQ(sim.verify(for_hw.data(), static_cast<int>(for_hw.size())), Check::kWrongChannel);
  const auto elsewhere = sign(r.key, "OTHER_COMMAND", 6, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(elsewhere), Check::kBadMac);
}

TEST(Verifier, AnOversizedOrMalformedDatagramIsRefusedUnread) {
  Rig r;
  std::vector<std::uint8_t> big(static_cast<std::size_t>(kMaxCommandBytes) + 1, 0);
  EXPECT_EQ(r.check(big), Check::kOversized);
  cdpr::command_t c = a_move();
  c.law = std::string(600, 'x');  // cannot even be signed: too long to be a command
  EXPECT_TRUE(sign(r.key, kChannel, 1, r.verifier.nonce(), c).empty());
  EXPECT_EQ(r.check({}), Check::kMalformed);
  auto d = r.signed_move();
  d[0] ^= 0xff;  // another type's fingerprint
  EXPECT_EQ(r.check(d), Check::kMalformed);
  EXPECT_STREQ(check_name(Check::kStaleNonce), "stale nonce");
  EXPECT_STREQ(check_name(Check::kWrongChannel), "wrong channel prefix");
}

}  // namespace
}  // namespace cdpr::host::auth
