// host/io (issue 20, nothing lost on disk): whole files by temporary name, fsync and rename; write
// errors (ENOSPC on /dev/full and on a full tmpfs, EIO) named; streamed files never replacing a
// previous run's, written in whole records.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "cdpr/host/io/atomic_file.hpp"

namespace cdpr::host {
namespace {

std::string make_temp_dir() {
  char tmpl[] = "/tmp/cdpr-io-XXXXXX";
  const char* d = ::mkdtemp(tmpl);
  EXPECT_NE(d, nullptr);
  return d ? d : "/tmp";
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

int entries(const std::string& dir) {
  int n = 0;
  DIR* d = ::opendir(dir.c_str());
  while (dirent* e = ::readdir(d))
    if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") ++n;
  ::closedir(d);
  return n;
}

TEST(AtomicFile, ReplacesWholeKeepsTheModeAndLeavesNoTemporary) {
  const std::string dir = make_temp_dir(), path = dir + "/robot.yaml";
  ASSERT_FALSE(write_file_atomic(path, "first\n"));
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  ASSERT_FALSE(write_file_atomic(path, "second\n"));
  EXPECT_EQ(slurp(path), "second\n");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(entries(dir), 1);  // no temporary file left beside it
  std::system(("rm -rf " + dir).c_str());
}

TEST(AtomicFile, DevFullIsAnIoErrorNamingTheFile) {
  const Error e = write_file_atomic("/dev/full", std::string(10000, 'x'));
  ASSERT_TRUE(e);
  EXPECT_EQ(e.status, Status::kIoError);
  EXPECT_NE(e.message.find("/dev/full"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("No space left"), std::string::npos) << e.message;
}

TEST(AtomicFile, ADirectoryThatCannotBeWrittenIsNamed) {
  const Error e = write_file_atomic("/nonexistent-dir/out.json", "{}");
  ASSERT_TRUE(e);
  EXPECT_NE(e.message.find("/nonexistent-dir/out.json"), std::string::npos) << e.message;
}

// A full file system (a 64 kB tmpfs in a private mount namespace, in a child process): the write
// fails with ENOSPC naming the file, the old file is intact and no temporary is left.
TEST(AtomicFile, AFullDiskKeepsTheOldFile) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::unshare(CLONE_NEWNS) != 0 || ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) _exit(77);
    const std::string dir = make_temp_dir();
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") != 0) _exit(77);
    const std::string path = dir + "/plan.csv";
    int rc = 0;
    if (write_file_atomic(path, "old,whole\n")) rc = 1;
    const Error e = write_file_atomic(path, std::string(1 << 20, 'y'));
    if (!e || e.status != Status::kIoError || e.message.find(path) == std::string::npos ||
        e.message.find("No space left") == std::string::npos)
      rc = 2;
    if (slurp(path) != "old,whole\n") rc = 3;
    if (entries(dir) != 1) rc = 4;
    ::umount(dir.c_str());
    ::rmdir(dir.c_str());
    _exit(rc);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "no private mount namespace with a tmpfs here (needs CAP_SYS_ADMIN)";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: first write, 2: no ENOSPC error naming the file, 3: old file changed, "
                                       "4: a temporary left";
}

TEST(AtomicFile, AnOutputOntoAnInputIsRefusedUnlessForced) {
  const std::string dir = make_temp_dir(), path = dir + "/robot.yaml";
  ASSERT_FALSE(write_file_atomic(path, "x\n"));
  ASSERT_EQ(::symlink(path.c_str(), (dir + "/link.yaml").c_str()), 0);
  for (const std::string& spelling : {path, dir + "/./robot.yaml", dir + "/link.yaml"}) {
    const Error e = refuse_output_onto_input({"--out", spelling}, {{"--robot", path}}, false);
    ASSERT_TRUE(e) << spelling;
    EXPECT_NE(e.message.find("--force"), std::string::npos) << e.message;
    EXPECT_FALSE(refuse_output_onto_input({"--out", spelling}, {{"--robot", path}}, true));
  }
  EXPECT_FALSE(refuse_output_onto_input({"--out", dir + "/other.yaml"}, {{"--robot", path}}, false));
  std::system(("rm -rf " + dir).c_str());
}

TEST(AtomicFile, AFileOverTheCapIsRefusedBeforeReading) {
  const std::string dir = make_temp_dir(), path = dir + "/big.json";
  ASSERT_FALSE(write_file_atomic(path, std::string(2000, ' ')));
  const Result<std::string> r = read_file_capped(path, 1000, "experiments files");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("larger than 1000 bytes"), std::string::npos) << r.error().message;
  EXPECT_TRUE(read_file_capped(path, 2000, "experiments files"));
  std::system(("rm -rf " + dir).c_str());
}

TEST(StreamFile, NeverReplacesAPreviousRunsFileSilently) {
  const std::string dir = make_temp_dir(), path = dir + "/run.csv";
  ASSERT_FALSE(write_file_atomic(path, "the failed run's record\n"));
  StreamFile f;
  const Error e = f.open(path, false, "the CSV");
  ASSERT_TRUE(e);
  EXPECT_NE(e.message.find("exists"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("--overwrite"), std::string::npos) << e.message;
  EXPECT_EQ(slurp(path), "the failed run's record\n");
  ASSERT_FALSE(f.open(path, true, "the CSV"));
  ASSERT_FALSE(f.append("a,b\n"));
  ASSERT_FALSE(f.close());
  EXPECT_EQ(slurp(path), "a,b\n");
  std::system(("rm -rf " + dir).c_str());
}

TEST(StreamFile, WritesWholeRecordsOnly) {
  const std::string dir = make_temp_dir(), path = dir + "/records.csv";
  StreamFile f;
  ASSERT_FALSE(f.open(path, false, "the CSV"));
  std::string all;
  for (int k = 0; k < 20000; ++k) {
    const std::string line = std::to_string(k) + "," + std::string(static_cast<std::size_t>(k % 97), 'z') + "\n";
    ASSERT_FALSE(f.append(line));
    all += line;
    // What the kernel has at any time (what a SIGKILL leaves) ends at a record's end.
    if (k % 1000 == 999) {
      const std::string now = slurp(path);
      ASSERT_TRUE(now.empty() || now.back() == '\n') << "a torn record at byte " << now.size();
      EXPECT_EQ(all.compare(0, now.size(), now), 0);
    }
  }
  ASSERT_FALSE(f.close());
  EXPECT_EQ(slurp(path), all);
  std::system(("rm -rf " + dir).c_str());
}

TEST(StreamFile, AFullDeviceIsAnErrorNamingTheFile) {
  StreamFile f;
  ASSERT_FALSE(f.open("/dev/full", false, "the LCM log"));
  (void)f.append(std::string(100, 'x'));
  const Error e = f.close();
  ASSERT_TRUE(e);
  EXPECT_EQ(e.status, Status::kIoError);
  EXPECT_NE(e.message.find("/dev/full"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace cdpr::host
