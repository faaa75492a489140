#include "cdpr/host/auth/identity.hpp"

#include <cerrno>
#include <cstring>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cdpr/host/io/bounded_file.hpp"

namespace cdpr::host::auth {
namespace {

constexpr char kDomain[] = "cdpr-signed-v1";
constexpr char kSecretTag[] = "cdpr-controller-identity";
constexpr char kPublicTag[] = "cdpr-controller";

std::int64_t read_be64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | p[k];
  return static_cast<std::int64_t>(v);
}

void write_be64(std::uint8_t* p, std::int64_t value) {
  const auto v = static_cast<std::uint64_t>(value);
  for (int k = 0; k < 8; ++k) p[k] = static_cast<std::uint8_t>(v >> (56 - 8 * k));
}

bool from_hex(const std::string& text, std::uint8_t* out, std::size_t n) {
  if (text.size() != 2 * n) return false;
  std::size_t got = 0;
  return sodium_hex2bin(out, n, text.c_str(), text.size(), nullptr, &got, nullptr) == 0 && got == n;
}

// The words of the first line that is not a comment or blank.
std::vector<std::string> first_line_words(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<std::string> w;
    std::string s;
    while (words >> s) w.push_back(s);
    if (w.empty() || w[0][0] == '#') continue;
    return w;
  }
  return {};
}

Identity from_seed(const std::uint8_t seed[crypto_sign_SEEDBYTES]) {
  Identity id;
  crypto_sign_seed_keypair(id.public_key.data(), id.secret_key.data(), seed);
  return id;
}

// Creates `path` with O_EXCL (never overwrites, never follows a link) and writes `text`.
Error write_new_file(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST)
      return make_error(Status::kInvalidArgument, path + ": exists; an identity file is never overwritten");
    return make_error(Status::kInvalidArgument, path + ": cannot create: " + std::strerror(errno));
  }
  bool ok = ::fchmod(fd, mode) == 0;
  ok = ok && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ok = ok && ::fsync(fd) == 0;
  const std::string why = std::strerror(errno);
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    return make_error(Status::kInvalidArgument, path + ": cannot write: " + why);
  }
  return Error::ok();
}

}  // namespace

std::string hex(const std::uint8_t* bytes, std::size_t n) {
  std::string out(2 * n + 1, '\0');
  sodium_bin2hex(&out[0], out.size(), bytes, n);
  out.resize(2 * n);
  return out;
}

std::string fingerprint(const PublicKey& k) {
  return hex(k.data(), 8);
}

Identity ephemeral_identity() {
  if (sodium_init() < 0) return {};
  std::uint8_t seed[crypto_sign_SEEDBYTES];
  randombytes_buf(seed, sizeof seed);
  const Identity id = from_seed(seed);
  sodium_memzero(seed, sizeof seed);
  return id;
}

Result<Identity> write_new_identity(const std::string& path) {
  if (sodium_init() < 0) return make_error(Status::kInvalidArgument, "libsodium could not start (no random source?)");
  const Identity id = ephemeral_identity();
  const std::string seed = hex(id.secret_key.data(), crypto_sign_SEEDBYTES);  // libsodium: sk = seed | pk
  const std::string secret =
      std::string("# cdpr controller identity: the secret key it signs with. Keep it secret.\n") +
      "# Its public half (" + path + ".pub) goes to the operators: cdpr-command --controller\n" + kSecretTag +
      " ed25519 " + seed + "\n";
  if (Error e = write_new_file(path, secret, 0600)) return e;
  const std::string pub = std::string("# cdpr controller identity (public): cdpr-command --controller FILE\n") +
                          kPublicTag + " ed25519 " + hex(id.public_key) + "\n";
  if (Error e = write_new_file(path + ".pub", pub, 0644)) {
    ::unlink(path.c_str());
    return e;
  }
  return id;
}

Result<Identity> load_identity(const std::string& path) {
  if (sodium_init() < 0) return make_error(Status::kInvalidArgument, "libsodium could not start");
  auto text = read_bounded_file(path, FileRules::secret(1024), "a controller identity");
  if (!text.ok()) return text.error();
  const auto w = first_line_words(*text);
  std::uint8_t seed[crypto_sign_SEEDBYTES];
  if (w.size() != 3 || w[0] != kSecretTag || w[1] != "ed25519" || !from_hex(w[2], seed, sizeof seed))
    return make_error(Status::kInvalidArgument,
                      path + ": not a controller identity (cdpr keygen --controller --out FILE writes one)");
  const Identity id = from_seed(seed);
  sodium_memzero(seed, sizeof seed);
  return id;
}

Result<PublicKey> load_public_identity(const std::string& file_or_hex) {
  if (sodium_init() < 0) return make_error(Status::kInvalidArgument, "libsodium could not start");
  PublicKey k{};
  std::string h = file_or_hex;
  if (h.compare(0, 8, "ed25519:") == 0) h = h.substr(8);
  if (from_hex(h, k.data(), k.size())) return k;
  FileRules rules = FileRules::input(1024);
  rules.max_mode = 0644;  // public, but nobody else may change it
  auto text = read_bounded_file(file_or_hex, rules, "a controller's public identity");
  if (!text.ok()) return text.error();
  const auto w = first_line_words(*text);
  if (w.size() == 3 && w[0] == kPublicTag && w[1] == "ed25519" && from_hex(w[2], k.data(), k.size())) return k;
  if (w.size() == 3 && w[0] == kSecretTag) {  // the secret file: its public half
    auto id = load_identity(file_or_hex);
    if (!id.ok()) return id.error();
    return id->public_key;
  }
  return make_error(Status::kInvalidArgument,
                    file_or_hex +
                        ": not a controller's public identity (\"cdpr-controller ed25519 "
                        "HEX\", the .pub file cdpr keygen --controller wrote; or ed25519:HEX)");
}

const char* signature_check_name(SignatureCheck c) {
  switch (c) {
    case SignatureCheck::kOk:
      return "signed by the controller";
    case SignatureCheck::kUnsigned:
      return "unsigned";
    case SignatureCheck::kForeign:
      return "not signed by the controller (forged, altered, or another identity's)";
    case SignatureCheck::kMalformed:
      return "malformed (too short to carry a signature)";
  }
  return "?";
}

namespace {
// What is signed: plain Ed25519 (crypto_sign_detached) over one buffer, not libsodium's multi-part
// Ed25519ph, so that Python's cryptography and Java 17's "Ed25519" verify the same bytes.
std::vector<std::uint8_t> signed_part(const std::string& channel, const std::uint8_t* data, int size) {
  const std::size_t n = channel.size() > 255 ? 255 : channel.size();
  const std::size_t label = sizeof kDomain - 1, body = static_cast<std::size_t>(size) - kSignatureBytes;
  std::vector<std::uint8_t> m(label + 1 + n + body);
  std::memcpy(m.data(), kDomain, label);
  m[label] = static_cast<std::uint8_t>(n);
  std::memcpy(m.data() + label + 1, channel.data(), n);
  std::memcpy(m.data() + label + 1 + n, data, body);
  return m;
}
}  // namespace

SignatureCheck verify_signed(const PublicKey& key, const std::string& channel, const std::uint8_t* data, int size,
                             SignedTrailer* trailer) {
  if (!data || size < 8 + kSignedTrailerBytes) return SignatureCheck::kMalformed;
  const std::uint8_t* sig = data + size - kSignatureBytes;
  const std::uint8_t* t = data + size - kSignedTrailerBytes;
  if (trailer) *trailer = SignedTrailer{read_be64(t), read_be64(t + 8), read_be64(t + 16)};
  bool zero = true;
  for (std::size_t k = 0; k < kSignatureBytes && zero; ++k) zero = sig[k] == 0;
  if (zero) return SignatureCheck::kUnsigned;
  const std::vector<std::uint8_t> m = signed_part(channel, data, size);
  return crypto_sign_verify_detached(sig, m.data(), m.size(), key.data()) == 0 ? SignatureCheck::kOk
                                                                               : SignatureCheck::kForeign;
}

Signer::Signer(const Identity& identity) : identity_(identity) {
  if (sodium_init() >= 0) randombytes_buf(&run_, sizeof run_);
  if (run_ == 0) run_ = 1;
}

bool Signer::sign(const std::string& channel, std::uint8_t* data, int size) {
  if (!data || size < 8 + kSignedTrailerBytes) return false;
  std::uint8_t* t = data + size - kSignedTrailerBytes;
  write_be64(t, run_);
  write_be64(t + 8, sequence_.fetch_add(1, std::memory_order_relaxed) + 1);
  write_be64(t + 16, nonce_.load(std::memory_order_relaxed));
  const std::vector<std::uint8_t> m = signed_part(channel, data, size);
  crypto_sign_detached(data + size - kSignatureBytes, nullptr, m.data(), m.size(), identity_.secret_key.data());
  return true;
}

}  // namespace cdpr::host::auth
