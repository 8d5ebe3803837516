// What a killed writer and other users leave beside a bundle (issue 12, item 11): the
// temporaries of a WriteNewBundle killed with SIGKILL are removed by the next one, nothing that
// is not provably such a leftover is touched, and -wal/-shm files this process may not write
// give an error that names them and says what to do.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "test_data.hpp"
#include "test_maps.hpp"

namespace reasonnavi::cache {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> TempNames(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) names.push_back(name);
  }
  return names;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// An SQLite file at `path`, as a killed writer leaves its temporary.
void MakeSqliteFile(const fs::path& path) {
  auto bundle = Bundle::Open(path, OpenMode::kCreate);
  ASSERT_TRUE(bundle) << bundle.error().message;
}

TEST(BundleRecovery, AbandonedTemporariesAreRemovedAndNothingElse) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("tmp");
  const fs::path bundle = dir / "site.db";
  MakeSqliteFile(dir / "site.db.tmp-Ab12Cd");
  WriteText(dir / "site.db.tmp-Ab12Cd-wal", std::string(4096, 'w'));
  WriteText(dir / "site.db.tmp-Zz99Yy-shm", std::string(512, 's'));  // Its temporary is gone.
  WriteText(dir / "site.db.tmp-Txt001", "not an SQLite file");       // Not ours.
  MakeSqliteFile(dir / "other.db.tmp-Ab12Cd");                       // Another bundle's.
  MakeSqliteFile(dir / "site.db.tmp-short");                         // Not mkstemp's name.
  // A writer that is still alive holds the lock on its temporary.
  MakeSqliteFile(dir / "site.db.tmp-Live01");
  const int live = ::open((dir / "site.db.tmp-Live01").c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(live, 0);
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  lock.l_len = 1;
  ASSERT_EQ(::fcntl(live, F_OFD_SETLK, &lock), 0);

  ASSERT_TRUE(WriteNewBundle(bundle, {testing::MakeTestMap("ground")}));
  ::close(live);

  EXPECT_FALSE(fs::exists(dir / "site.db.tmp-Ab12Cd"));
  EXPECT_FALSE(fs::exists(dir / "site.db.tmp-Ab12Cd-wal"));
  EXPECT_FALSE(fs::exists(dir / "site.db.tmp-Zz99Yy-shm"));
  EXPECT_TRUE(fs::exists(dir / "site.db.tmp-Txt001"));
  EXPECT_TRUE(fs::exists(dir / "other.db.tmp-Ab12Cd"));
  EXPECT_TRUE(fs::exists(dir / "site.db.tmp-short"));
  EXPECT_TRUE(fs::exists(dir / "site.db.tmp-Live01"));
  auto opened = Bundle::Open(bundle, OpenMode::kReadOnly);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(opened->IntegrityCheck());
}

// A child process writes a large new bundle and is killed with SIGKILL while its temporary
// exists; the next WriteNewBundle removes the leftovers and writes the bundle.
TEST(BundleRecovery, TheRunAfterAKilledWriterRemovesItsTemporary) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("kill");
  const SiteMap big = testing::MakeTestMap("ground", 7, 1500, 1500, 6);
  fs::path bundle;
  bool killed_mid_write = false;
  for (int attempt = 0; attempt < 5 && !killed_mid_write; ++attempt) {
    bundle = dir / ("site" + std::to_string(attempt) + ".db");
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const Status written = WriteNewBundle(bundle, {big});
      ::_exit(written ? 0 : 1);
    }
    // Waits for the temporary to appear (or the child to finish first: then try again).
    int status = 0;
    while (TempNames(dir).empty() && ::waitpid(child, &status, WNOHANG) == 0) {
    }
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
    killed_mid_write = WIFSIGNALED(status) && !fs::exists(bundle) && !TempNames(dir).empty();
    if (!killed_mid_write) fs::remove_all(dir), fs::create_directories(dir);
  }
  ASSERT_TRUE(killed_mid_write) << "the child finished before it could be killed, 5 times";
  ASSERT_TRUE(WriteNewBundle(bundle, {testing::MakeTestMap("ground")}));
  EXPECT_TRUE(TempNames(dir).empty()) << TempNames(dir).front();
  auto opened = Bundle::Open(bundle, OpenMode::kReadOnly);
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_TRUE(opened->IntegrityCheck());
}

// Opens `bundle` read-write as `uid` (a child process when this one is root); the error text,
// or "" when it opened.
std::string OpenReadWriteAs(const fs::path& bundle, uid_t uid) {
  if (::geteuid() != 0) {
    auto opened = Bundle::Open(bundle, OpenMode::kReadWrite);
    return opened ? "" : opened.error().message;
  }
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return "pipe failed";
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(pipe_fds[0]);
    if (::setgid(uid) != 0 || ::setuid(uid) != 0) ::_exit(2);
    auto opened = Bundle::Open(bundle, OpenMode::kReadWrite);
    const std::string message = opened ? "" : opened.error().message;
    (void)!::write(pipe_fds[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string message;
  char buffer[1024];
  for (ssize_t got = 0; (got = ::read(pipe_fds[0], buffer, sizeof(buffer))) > 0;) {
    message.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  return message;
}

TEST(BundleRecovery, ForeignWalAndShmGiveAnErrorThatSaysWhatToDo) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("foreign");
  const fs::path bundle = dir / "site.db";
  ASSERT_TRUE(WriteNewBundle(bundle, {testing::MakeTestMap("ground")}));
  fs::path wal = bundle;
  wal += "-wal";
  fs::path shm = bundle;
  shm += "-shm";
  WriteText(wal, "");
  WriteText(shm, std::string(32768, '\0'));
  // The owner: this process, or uid 65534 when root (root may write anything); the files
  // belong to another user (uid 65533) or, without root, are read-only.
  const uid_t owner = ::geteuid() == 0 ? 65534 : ::geteuid();
  if (::geteuid() == 0) {
    ASSERT_EQ(::chown(dir.c_str(), owner, owner), 0);
    ASSERT_EQ(::chown(bundle.c_str(), owner, owner), 0);
    ASSERT_EQ(::chown(wal.c_str(), 65533, 65533), 0);
    ASSERT_EQ(::chown(shm.c_str(), 65533, 65533), 0);
  }
  ASSERT_EQ(::chmod(wal.c_str(), 0444), 0);
  ASSERT_EQ(::chmod(shm.c_str(), 0444), 0);
  const std::string message = OpenReadWriteAs(bundle, owner);
  EXPECT_NE(message.find(wal.string()), std::string::npos) << message;
  EXPECT_NE(message.find("another user's read-only open"), std::string::npos) << message;
  EXPECT_NE(message.find("remove " + wal.string() + " and " + shm.string()), std::string::npos)
      << message;
  // Done as it says, the owner can write again.
  fs::remove(wal);
  fs::remove(shm);
  EXPECT_EQ(OpenReadWriteAs(bundle, owner), "");
}

}  // namespace
}  // namespace reasonnavi::cache
