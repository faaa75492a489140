// Authenticated commands (host/auth): key files (keygen never overwrites, mode 0600; a FIFO, another
// owner's file, a wrong size or a mode more open than 0640 refused at once) and each check of the
// verifier, on real signed datagrams: a good command passes once, and each way of getting it wrong
// fails with its own check named; the MAC binds the controller; the counter is per sender across
// nonces. The controller's identity: what it signs verifies, anything else does not.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/auth/identity.hpp"
#include "cdpr/host/auth/operators.hpp"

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
  const auto a = write_new_key(path, "alice");
  ASSERT_TRUE(a.ok()) << a.error().message;
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_LT(st.st_size, 200);  // one line of text and a comment
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  const auto again = write_new_key(path, "alice");
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("never overwritten"), std::string::npos) << again.error().message;
  const auto loaded = load_key(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->bytes, a->bytes);  // the file is what was written, unchanged by the refusal
  EXPECT_EQ(loaded->id, a->id);
  EXPECT_EQ(loaded->name, "alice");
  const auto b = write_new_key(dir.path + "/second.key", "bob");
  ASSERT_TRUE(b.ok());
  EXPECT_NE(b->bytes, a->bytes);  // random, not a constant
  EXPECT_NE(b->id, a->id);
  // A symbolic link is not followed (not even a dangling one).
  ASSERT_EQ(symlink((dir.path + "/elsewhere").c_str(), (dir.path + "/link.key").c_str()), 0);
  EXPECT_FALSE(write_new_key(dir.path + "/link.key", "x").ok());
  EXPECT_FALSE(write_new_key(dir.path + "/bad.key", "a b").ok());  // not a name
  EXPECT_EQ(access((dir.path + "/bad.key").c_str(), F_OK), -1);
  EXPECT_NE(access((dir.path + "/elsewhere").c_str(), F_OK), 0);
}

TEST(KeyFile, WrongSizeOrAModeMoreOpenThan0640IsRefused) {
  TempDir dir;
  const std::string path = dir.path + "/k";
  ASSERT_TRUE(write_new_key(path, "k").ok());
  ASSERT_EQ(chmod(path.c_str(), 0640), 0);
  EXPECT_TRUE(load_key(path).ok());
  for (unsigned mode : {0644u, 0660u, 0604u, 0741u}) {
    ASSERT_EQ(chmod(path.c_str(), mode), 0);
    const auto k = load_key(path);
    ASSERT_FALSE(k.ok()) << std::oct << mode;
    EXPECT_NE(k.error().message.find("more open than 0640"), std::string::npos) << k.error().message;
  }
  for (int size : {0, 31, 33, 64, 5000}) {
    const std::string p = dir.path + "/s" + std::to_string(size);
    { std::ofstream(p) << std::string(static_cast<std::size_t>(size), 'k'); }
    ASSERT_EQ(chmod(p.c_str(), 0600), 0);
    const auto k = load_key(p);
    ASSERT_FALSE(k.ok()) << size;
    EXPECT_NE(k.error().message.find(size > 1024 ? "more than the 1024" : "not a command key"), std::string::npos)
        << k.error().message;
  }
  EXPECT_FALSE(load_key(dir.path + "/missing").ok());
  EXPECT_FALSE(load_key(dir.path).ok());  // a directory
}

TEST(KeyFile, ARawKeyOfEarlierVersionsIsReadAndNamedAfterItsFile) {
  TempDir dir;
  const std::string path = dir.path + "/command.key";
  { std::ofstream(path) << std::string(32, '\x42'); }
  ASSERT_EQ(chmod(path.c_str(), 0600), 0);
  const auto k = load_key(path);
  ASSERT_TRUE(k.ok()) << k.error().message;
  EXPECT_EQ(k->name, "command");
  EXPECT_EQ(k->bytes[0], 0x42);
  EXPECT_EQ(k->id, key_id(k->bytes));
}

TEST(KeyFile, AFifoIsRefusedAtOnceNotWaitedOn) {
  TempDir dir;
  const std::string fifo = dir.path + "/fifo.key";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto k = load_key(fifo);  // (a blocking open would hang here: no writer)
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.error().message.find("a FIFO, not a regular file"), std::string::npos) << k.error().message;
  const auto dev = load_key("/dev/zero");
  ASSERT_FALSE(dev.ok());
  EXPECT_NE(dev.error().message.find("character device"), std::string::npos) << dev.error().message;
}

TEST(KeyFile, AKeyOwnedByAnotherUserIsRefusedWhateverItsMode) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to give a file to another user";
  TempDir dir;
  const std::string path = dir.path + "/k";
  ASSERT_TRUE(write_new_key(path, "k").ok());
  ASSERT_EQ(chown(path.c_str(), 12345, 12345), 0);
  const auto k = load_key(path);
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.error().message.find("owned by uid 12345"), std::string::npos) << k.error().message;
  ASSERT_EQ(chown(path.c_str(), 0, 0), 0);
  EXPECT_TRUE(load_key(path).ok());
}

TEST(Operators, EachKeyWithWhatItMayDoAndAStopAlwaysAllowed) {
  TempDir dir;
  ASSERT_TRUE(write_new_key(dir.path + "/alice.key", "alice").ok());
  ASSERT_TRUE(write_new_key(dir.path + "/bob.key", "bob").ok());
  const std::string ops = dir.path + "/operators.yaml";
  auto write = [&](const std::string& text) {
    std::ofstream(ops) << text;
    chmod(ops.c_str(), 0640);
  };
  write("- key: alice.key\n  may: [move, reset, shutdown, enable]\n- key: " + dir.path + "/bob.key\n  may: []\n");
  const auto keys = load_operators(ops);
  ASSERT_TRUE(keys.ok()) << keys.error().message;
  ASSERT_EQ(keys->size(), 2u);
  EXPECT_EQ((*keys)[0].name, "alice");
  EXPECT_EQ((*keys)[0].may, kMayAll);
  EXPECT_EQ((*keys)[1].name, "bob");
  EXPECT_EQ((*keys)[1].may, 0u);
  EXPECT_EQ(permissions_text(0), "stop only");
  EXPECT_EQ(permission_for(cdpr::command_t::STOP), 0u);  // never refused for a permission
  EXPECT_EQ(permission_for(cdpr::command_t::QUICK_STOP), 0u);
  EXPECT_EQ(permission_for(cdpr::command_t::MOVE), kMayMove);
  EXPECT_EQ(permission_for(cdpr::command_t::SHUTDOWN), kMayShutdown);
  for (const std::string& bad :
       {std::string("- key: alice.key\n  may: [fly]\n"), std::string("- key: alice.key\n- key: alice.key\n"),
        std::string("- key: alice.key\n  colour: red\n"), std::string("- key: nobody.key\n"),
        std::string("key: alice.key\n"), std::string("- [unclosed\n")}) {
    write(bad);
    const auto k = load_operators(ops);
    EXPECT_FALSE(k.ok()) << bad;
    if (!k.ok()) EXPECT_NE(k.error().message.find("operators file"), std::string::npos) << k.error().message;
  }
  write("- key: alice.key\n");
  ASSERT_EQ(chmod(ops.c_str(), 0666), 0);  // anyone could give themselves a key
  EXPECT_FALSE(load_operators(ops).ok());
}

TEST(Identity, WhatTheControllerSignsVerifiesAndNothingElse) {
  TempDir dir;
  const auto id = write_new_identity(dir.path + "/ctl.key");
  ASSERT_TRUE(id.ok()) << id.error().message;
  struct stat st {};
  ASSERT_EQ(stat((dir.path + "/ctl.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  ASSERT_EQ(stat((dir.path + "/ctl.key.pub").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0644u);
  EXPECT_FALSE(write_new_identity(dir.path + "/ctl.key").ok());  // never overwritten
  const auto loaded = load_identity(dir.path + "/ctl.key");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->public_key, id->public_key);
  const auto pub = load_public_identity(dir.path + "/ctl.key.pub");
  ASSERT_TRUE(pub.ok()) << pub.error().message;
  EXPECT_EQ(*pub, id->public_key);
  const auto by_hex = load_public_identity("ed25519:" + hex(id->public_key));
  ASSERT_TRUE(by_hex.ok());
  EXPECT_EQ(*by_hex, id->public_key);
  EXPECT_FALSE(load_public_identity("ed25519:1234").ok());

  Signer signer(*id);
  signer.set_nonce(77);
  std::vector<std::uint8_t> msg(40 + kSignedTrailerBytes, 0x11);
  ASSERT_TRUE(signer.sign("CDPR_EVENTS", msg.data(), static_cast<int>(msg.size())));
  SignedTrailer t;
  EXPECT_EQ(verify_signed(id->public_key, "CDPR_EVENTS", msg.data(), static_cast<int>(msg.size()), &t),
            SignatureCheck::kOk);
  EXPECT_EQ(t.run, signer.run());
  EXPECT_EQ(t.sequence, 1);
  EXPECT_EQ(t.nonce, 77);
  EXPECT_EQ(verify_signed(id->public_key, "CDPR_SIM_EVENTS", msg.data(), static_cast<int>(msg.size())),
            SignatureCheck::kForeign);  // moved to another channel
  const Identity other = ephemeral_identity();
  EXPECT_EQ(verify_signed(other.public_key, "CDPR_EVENTS", msg.data(), static_cast<int>(msg.size())),
            SignatureCheck::kForeign);  // another controller's
  for (std::size_t at : {std::size_t{0}, std::size_t{20}, msg.size() - kSignedTrailerBytes + 9, msg.size() - 1}) {
    auto altered = msg;
    altered[at] ^= 0x01;  // the type, the body, the sequence, the signature
    EXPECT_EQ(verify_signed(id->public_key, "CDPR_EVENTS", altered.data(), static_cast<int>(altered.size())),
              SignatureCheck::kForeign)
        << at;
  }
  std::vector<std::uint8_t> plain(40 + kSignedTrailerBytes, 0x11);
  std::fill(plain.end() - 64, plain.end(), 0);
  EXPECT_EQ(verify_signed(id->public_key, "CDPR_EVENTS", plain.data(), static_cast<int>(plain.size())),
            SignatureCheck::kUnsigned);
  ASSERT_TRUE(signer.sign("CDPR_EVENTS", msg.data(), static_cast<int>(msg.size())));
  verify_signed(id->public_key, "CDPR_EVENTS", msg.data(), static_cast<int>(msg.size()), &t);
  EXPECT_EQ(t.sequence, 2);  // increasing
}

PublicKey a_controller(unsigned char fill) {
  PublicKey k{};
  for (auto& b : k) b = fill++;
  return k;
}

const PublicKey kController = a_controller(0x30);

struct Rig {
  Key key = a_key(1);
  Verifier verifier{kChannel, kController};
  std::int64_t counter = 100;
  Rig() { EXPECT_FALSE(verifier.add_key(key)); }
  std::vector<std::uint8_t> signed_move(const std::string& channel = kChannel) {
    cdpr::command_t c = a_move();
    return sign(key, kController, channel, ++counter, verifier.nonce(), c);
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
  const auto older = sign(r.key, kController, kChannel, 50, r.verifier.nonce(), c);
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
  Verifier restarted(kChannel, kController);
  ASSERT_FALSE(restarted.add_key(r.key));
  EXPECT_NE(restarted.nonce(), r.verifier.nonce());
  EXPECT_EQ(restarted.verify(kept.data(), static_cast<int>(kept.size())), Check::kStaleNonce);
  cdpr::command_t c = a_move();
  const auto fresh = sign(r.key, kController, kChannel, 1, restarted.nonce(), c);
  EXPECT_EQ(restarted.verify(fresh.data(), static_cast<int>(fresh.size())), Check::kOk);
  // The counter is per sender across nonces: a lower one under the next nonce is still a replay,
  // and the refusal can say the last one accepted (the sender's client goes on above it).
  restarted.rotate();
  const auto later = sign(r.key, kController, kChannel, 0, restarted.nonce(), c);
  EXPECT_EQ(restarted.verify(later.data(), static_cast<int>(later.size())), Check::kReplayedCounter);
  EXPECT_EQ(restarted.last_counter(r.key.id), 1);
  const auto above = sign(r.key, kController, kChannel, 2, restarted.nonce(), c);
  EXPECT_EQ(restarted.verify(above.data(), static_cast<int>(above.size())), Check::kOk);
}

// Issue 41: an older MOVE signed under the previous nonce was accepted after a newer STOP (the
// counter was per nonce); two operators' counters never collide (one key, one counter each).
TEST(Verifier, AnOlderCommandUnderThePreviousNonceIsRefusedAfterANewerOne) {
  Rig r;
  cdpr::command_t move = a_move(), stop{};
  stop.command = cdpr::command_t::STOP;
  const auto old_move = sign(r.key, kController, kChannel, 10, r.verifier.nonce(), move);
  r.verifier.rotate();
  const auto new_stop = sign(r.key, kController, kChannel, 11, r.verifier.nonce(), stop);
  EXPECT_EQ(r.check(new_stop), Check::kOk);
  EXPECT_EQ(r.check(old_move), Check::kReplayedCounter);
  // A second operator with a clock 1.5 s behind: their own counter, never compared with the first's.
  const Key bob = a_key(50);
  ASSERT_FALSE(r.verifier.add_key(bob));
  const auto bobs = sign(bob, kController, kChannel, 11 - 1500000000LL, r.verifier.nonce(), stop);
  EXPECT_EQ(r.check(bobs), Check::kOk);
}

// Two robots sharing the operator's key and channel prefix: a command for one is refused by the other.
TEST(Verifier, ACommandForAnotherControllerIsABadMacEvenWithItsNonce) {
  Rig a;
  Verifier b(kChannel, a_controller(0x90), a.verifier.nonce());  // robot B, even with A's nonce
  ASSERT_FALSE(b.add_key(a.key));
  const auto for_a = a.signed_move();
  EXPECT_EQ(b.verify(for_a.data(), static_cast<int>(for_a.size())), Check::kBadMac);
  EXPECT_EQ(a.check(for_a), Check::kOk);
}

// The cheap checks come first: a stale nonce or a replayed counter costs no MAC. Here a datagram
// with a wrong MAC and a stale nonce is refused as stale (the MAC was never computed), and one
// with a wrong MAC and an old counter as replayed.
TEST(Verifier, AStaleNonceOrAnOldCounterIsRefusedBeforeTheMac) {
  Rig r;
  ASSERT_EQ(r.check(r.signed_move()), Check::kOk);
  cdpr::command_t c = a_move();
  auto stale = sign(r.key, kController, kChannel, 500, 12345, c);
  stale.back() ^= 0xff;
  EXPECT_EQ(r.check(stale), Check::kStaleNonce);
  auto old = sign(r.key, kController, kChannel, 1, r.verifier.nonce(), c);
  old.back() ^= 0xff;
  EXPECT_EQ(r.check(old), Check::kReplayedCounter);
  EXPECT_EQ(r.verifier.count(Check::kBadMac), 0u);
}

// A reload keeps the counters of the keys that stay (no replay window opens) and drops the others.
TEST(Verifier, AReloadKeepsTheCountersOfKeysThatStayAndRevokesTheRest) {
  Rig r;
  const Key bob = a_key(50);
  ASSERT_FALSE(r.verifier.add_key(bob));
  const auto first = r.signed_move();
  ASSERT_EQ(r.check(first), Check::kOk);
  ASSERT_FALSE(r.verifier.set_keys({r.key}));  // bob revoked
  EXPECT_EQ(r.check(first), Check::kReplayedCounter);
  cdpr::command_t c = a_move();
  const auto bobs = sign(bob, kController, kChannel, 1, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(bobs), Check::kUnknownSender);
  EXPECT_EQ(r.check(r.signed_move()), Check::kOk);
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
  const auto forged = sign(forger, kController, kChannel, 1000, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(forged), Check::kBadMac);
  EXPECT_EQ(r.verifier.count(Check::kBadMac), 2u);
  // And nothing was accepted, so the right command still passes.
  EXPECT_EQ(r.check(r.signed_move()), Check::kOk);
}

TEST(Verifier, AnUnknownSenderOrAnUnauthenticatedCommandIsRefusedAsSuch) {
  Rig r;
  const Key other = a_key(9);
  cdpr::command_t c = a_move();
  const auto d = sign(other, kController, kChannel, 1, r.verifier.nonce(), c);
  EXPECT_EQ(r.check(d), Check::kUnknownSender);
  cdpr::command_t plain = a_move();  // as an old cdpr-command (or an attacker without a key) sends it
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(plain.getEncodedSize()));
  plain.encode(buf.data(), 0, static_cast<int>(buf.size()));
  EXPECT_EQ(r.check(buf), Check::kUnknownSender);
  Verifier nobody(kChannel, kController);  // no key at all: everything is refused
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

TEST(Verifier, ACommandForTheOtherPrefixOrAnotherChannelIsABadMac) {
  Rig r;
  EXPECT_EQ(r.check(r.signed_move("CDPR_SIM_COMMAND")), Check::kBadMac);
  EXPECT_EQ(r.check(r.signed_move("OTHER_COMMAND")), Check::kBadMac);
  // The stop lane: verified over its own channel.
  const auto on_lane = r.signed_move("CDPR_STOP");
  EXPECT_EQ(r.verifier.verify_on("CDPR_STOP", on_lane.data(), static_cast<int>(on_lane.size())), Check::kOk);
}

TEST(Verifier, AnOversizedOrMalformedDatagramIsRefusedUnread) {
  Rig r;
  std::vector<std::uint8_t> big(static_cast<std::size_t>(kMaxCommandBytes) + 1, 0);
  EXPECT_EQ(r.check(big), Check::kOversized);
  cdpr::command_t c = a_move();
  c.law = std::string(600, 'x');  // cannot even be signed: too long to be a command
  EXPECT_TRUE(sign(r.key, kController, kChannel, 1, r.verifier.nonce(), c).empty());
  EXPECT_EQ(r.check({}), Check::kMalformed);
  auto d = r.signed_move();
  d[0] ^= 0xff;  // another type's fingerprint
  EXPECT_EQ(r.check(d), Check::kMalformed);
  EXPECT_STREQ(check_name(Check::kStaleNonce), "stale nonce");
}

}  // namespace
}  // namespace cdpr::host::auth
