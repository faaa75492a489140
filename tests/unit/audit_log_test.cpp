// The audit log of commands (host/lcm/audit_log.hpp): whole lines, each with its time, appended to an
// existing file, and rotated past its size (FILE -> FILE.1 -> ... FILE.<keep>, the oldest dropped).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "cdpr/host/lcm/audit_log.hpp"

namespace cdpr::host {
namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/cdpr-audit-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int lines(const std::string& text) {
  int n = 0;
  for (const char c : text) n += c == '\n';
  return n;
}

TEST(AuditLog, WholeTimedLinesAppendedAndRotatedPastItsSize) {
  TempDir dir;
  const std::string path = dir.path + "/commands.log";
  { std::ofstream(path) << "an earlier run's line\n"; }
  AuditLog log;
  ASSERT_FALSE(log.open(path, 1000, 2));
  log.write("alice (0123) STOP #5: taken: latched for the next cycle");
  const std::string first = read(path);
  EXPECT_EQ(first.rfind("an earlier run's line\n", 0), 0u) << "the earlier lines were not kept";
  EXPECT_TRUE(
      std::regex_search(first, std::regex(R"(\n\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z alice \(0123\) STOP #5: taken)")))
      << first;
  for (int k = 0; k < 60; ++k) log.write("bob (4567) MOVE #" + std::to_string(k) + ": refused: not permitted");
  struct stat st {};
  ASSERT_EQ(stat((path + ".1").c_str(), &st), 0) << "not rotated";
  ASSERT_EQ(stat((path + ".2").c_str(), &st), 0) << "not rotated twice";
  EXPECT_NE(stat((path + ".3").c_str(), &st), 0) << "more kept than asked";
  for (const std::string& f : {path, path + ".1", path + ".2"}) {
    const std::string t = read(f);
    EXPECT_LE(t.size(), 1000u) << f;
    EXPECT_EQ(t.back(), '\n') << f;  // whole lines only
  }
  const std::string last = read(path);
  EXPECT_NE(last.find("MOVE #59: refused"), std::string::npos) << last;
  EXPECT_EQ(log.lines(), 61u);
  EXPECT_GT(lines(read(path)) + lines(read(path + ".1")) + lines(read(path + ".2")), 10);
}

TEST(AuditLog, ANonRegularFileOrAnUnwritablePlaceIsRefusedNamingIt) {
  TempDir dir;
  AuditLog a;
  const Error e = a.open(dir.path);  // a directory
  ASSERT_TRUE(e);
  EXPECT_NE(e.message.find("--audit"), std::string::npos) << e.message;
  AuditLog b;
  ASSERT_TRUE(b.open(dir.path + "/no/such/dir/log"));
  AuditLog journal_only;
  EXPECT_FALSE(journal_only.open(""));
  journal_only.write("a line in the journal only");
  EXPECT_EQ(journal_only.lines(), 1u);
}

}  // namespace
}  // namespace cdpr::host
