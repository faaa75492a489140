// Files that cannot exhaust a program (issue 41): each crafted file is refused before it costs more
// than its cap, naming the cap. A vendor EDS: only a regular file (a FIFO is refused at once, never
// waited on; /dev/zero is not read), at most kMaxEdsBytes, at most kMaxEdsSections sections, parsed
// in linear time (19 000 sections, under the cap, parse: the quadratic parser took about 59 s for
// 40 000). The experiments file of cdpr ident: the row cap applied while parsing (2.7 million empty
// rows in 8 MB ran for over a minute before the cap refused them).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "cdpr/host/canopen/device_description.hpp"
#include "cdpr/host/canopen/drive_configuration.hpp"
#include "cdpr/host/identification/experiment_rows.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/cdpr-crafted-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

std::string sections(std::size_t n) {
  std::string t = "[FileInfo]\nFileName=x.eds\n";
  for (std::size_t k = 0; k < n; ++k) t += "[S" + std::to_string(k) + "]\nA=1\n";
  return t;
}

TEST(CraftedEds, AFifoADeviceOrAFileBeyondTheCapIsRefusedBeforeReading) {
  TempDir dir;
  const std::string fifo = dir.path + "/drive.eds";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  auto f = canopen::load_device_description(fifo);  // a blocking open would wait for a writer for ever
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("a FIFO, not a regular file"), std::string::npos) << f.error().message;
  auto z = canopen::load_device_description("/dev/zero");
  ASSERT_FALSE(z.ok());
  EXPECT_NE(z.error().message.find("character device"), std::string::npos) << z.error().message;
  const std::string big = dir.path + "/big.eds";
  ASSERT_EQ(truncate((std::ofstream(big), big.c_str()), canopen::kMaxEdsBytes + 1), 0);  // sparse: no disk
  auto b = canopen::load_device_description(big);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().status, Status::kCapacityExceeded);
  EXPECT_NE(b.error().message.find("more than the 4194304"), std::string::npos) << b.error().message;
}

TEST(CraftedEds, MoreSectionsThanTheCapAreRefusedWhileParsing) {
  auto d = canopen::parse_device_description(sections(canopen::kMaxEdsSections + 5), "crafted.eds");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("more than 20000 sections"), std::string::npos) << d.error().message;
}

// Under the cap, many sections and many keys parse in linear time: with the old lists this was
// about 13 s (19 000 sections) and its duplicate checks quadratic; a duplicate far down is still found.
TEST(CraftedEds, ManySectionsUnderTheCapParseAndALateDuplicateIsFound) {
  auto d = canopen::parse_device_description(sections(canopen::kMaxEdsSections - 10), "many.eds");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->sections.size(), canopen::kMaxEdsSections - 9);
  auto dup = canopen::parse_device_description(sections(15000) + "[s3]\nB=2\n", "dup.eds");
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.error().message.find("[s3] appears twice"), std::string::npos) << dup.error().message;
  std::string keys = "[FileInfo]\n";
  for (int k = 0; k < 30000; ++k) keys += "K" + std::to_string(k) + "=1\n";
  auto many = canopen::parse_device_description(keys + "k7=2\n", "keys.eds");
  ASSERT_FALSE(many.ok());
  EXPECT_NE(many.error().message.find("k7 is given twice"), std::string::npos) << many.error().message;
}

TEST(CraftedEds, TheVirtualDrivesEdsStillParsesAndNamesItsObjects) {
  auto d = canopen::parse_device_description(canopen::virtual_drive_eds(), "virtual.eds");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_FALSE(d->object_name(0x6040).empty());  // the controlword
  EXPECT_EQ(d->object_name(0x5fff), "");
}

TEST(CraftedExperiments, MillionsOfEmptyRowsAreRefusedWhileParsing) {
  const Robot robot = test::load_robot("unibo-4cable");
  std::string text = "{\"rows\": [";
  const int n = 2000000;  // 6 MB, under the 8 MiB file cap
  for (int k = 0; k < n; ++k) text += k ? ",{}" : "{}";
  text += "]}";
  ASSERT_LT(text.size(), kMaxExperimentsBytes);
  auto rows = parse_experiments(text, robot);
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.error().message.find("more than 10000 rows"), std::string::npos) << rows.error().message;
  EXPECT_NE(rows.error().message.find("while parsing"), std::string::npos) << rows.error().message;
  std::string scalars = "{\"source\": [1, 2, 3], \"rows\": [";  // another array's elements are not rows
  for (int k = 0; k < 20000; ++k) scalars += k ? ",0" : "0";
  auto s = parse_experiments(scalars + "]}", robot);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("more than 10000 rows"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace cdpr::host
