// Output files: what each kind of path gets (output.hpp). A regular file is replaced through a
// rename; a symbolic link keeps pointing at its target, which is replaced; FIFOs, devices,
// sockets and file descriptors are written in place and stay what they were; directories,
// missing folders and loops of links are refused; and a failing set of outputs leaves nothing.
// The oracles are the file system itself (lstat, readlink, the bytes read back) and the other
// end of a FIFO, a pipe or a socket.
#include "cpmsim/io/output.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"

namespace cpmsim {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Reads from fd until end of file.
std::string drain(int fd) {
  std::string s;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    s.append(buf, static_cast<std::size_t>(n));
  }
  return s;
}

mode_t lstat_mode(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

// Temporary files write_file_atomic would leave: ".<name>.tmp-XXXXXXXX".
int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    n += e.path().filename().string().find(".tmp-") != std::string::npos ? 1 : 0;
  }
  return n;
}

// More than any of these outputs, so that a writer can finish into a pipe without a reader.
const std::string kBig(200000, 'x');

class Output : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("cpmsim_output_test_") + info->name() + "_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
  fs::path dir_;
};

TEST_F(Output, NewAndRegularFilesAreWrittenWhole) {
  const fs::path p = dir_ / "out.json";
  write_file_atomic(p, "first\n");
  EXPECT_EQ(read_all(p), "first\n");
  write_file_atomic(p, "second, longer\n");
  EXPECT_EQ(read_all(p), "second, longer\n");
  EXPECT_TRUE(S_ISREG(lstat_mode(p)));
  EXPECT_EQ(temporaries_in(dir_), 0);
}

TEST_F(Output, ReplacementKeepsThePermissions) {
  const fs::path p = dir_ / "shared.csv";
  write(p, "old\n");
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  write_file_atomic(p, "new\n");
  EXPECT_EQ(read_all(p), "new\n");
  EXPECT_EQ(lstat_mode(p) & 07777, 0640u);
}

TEST_F(Output, SymlinkIsKeptAndItsTargetReplaced) {
  const fs::path target = dir_ / "target.json";
  const fs::path link = dir_ / "link.json";
  write(target, "old\n");
  fs::create_symlink("target.json", link);
  write_file_atomic(link, "new\n");
  EXPECT_TRUE(S_ISLNK(lstat_mode(link)));
  EXPECT_EQ(fs::read_symlink(link), fs::path("target.json"));
  EXPECT_TRUE(S_ISREG(lstat_mode(target)));
  EXPECT_EQ(read_all(target), "new\n");
  EXPECT_EQ(temporaries_in(dir_), 0);
}

// A relative link in one folder to a link in another, to a file in a third: the temporary file
// goes beside the final target (a rename cannot cross file systems), none stays anywhere.
TEST_F(Output, ChainOfRelativeLinksAcrossFolders) {
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  fs::create_directories(dir_ / "c");
  write(dir_ / "c" / "data.csv", "old\n");
  fs::create_symlink("../c/data.csv", dir_ / "b" / "middle.csv");
  fs::create_symlink("../b/middle.csv", dir_ / "a" / "out.csv");
  write_file_atomic(dir_ / "a" / "out.csv", "new\n");
  EXPECT_EQ(read_all(dir_ / "c" / "data.csv"), "new\n");
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "a" / "out.csv")));
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "b" / "middle.csv")));
  for (const char* d : {"a", "b", "c"}) EXPECT_EQ(temporaries_in(dir_ / d), 0) << d;
}

// Documented choice: a dangling link creates its target, as `>` in a shell does.
TEST_F(Output, DanglingSymlinkCreatesItsTarget) {
  const fs::path link = dir_ / "link.json";
  fs::create_symlink("made.json", link);
  check_output_path(link);
  write_file_atomic(link, "made\n");
  EXPECT_TRUE(S_ISLNK(lstat_mode(link)));
  EXPECT_EQ(read_all(dir_ / "made.json"), "made\n");
}

TEST_F(Output, DanglingSymlinkIntoAMissingFolderNamesLinkAndFolder) {
  const fs::path link = dir_ / "link.json";
  fs::create_symlink("nowhere/made.json", link);
  for (int call = 0; call < 2; ++call) {
    try {
      if (call == 0) check_output_path(link);
      if (call == 1) write_file_atomic(link, "x");
      FAIL() << "no throw, call " << call;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(link.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find("nowhere/made.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
    }
  }
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
  EXPECT_TRUE(S_ISLNK(lstat_mode(link)));
}

TEST_F(Output, LoopOfLinksIsRefused) {
  fs::create_symlink("b.json", dir_ / "a.json");
  fs::create_symlink("a.json", dir_ / "b.json");
  try {
    write_file_atomic(dir_ / "a.json", "x");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic links"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "a.json")));
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "b.json")));
}

TEST_F(Output, DirectoryAndMissingFolderAreRefused) {
  EXPECT_THROW(check_output_path(dir_), InputError);
  EXPECT_THROW(write_file_atomic(dir_, "x"), InputError);
  EXPECT_THROW(check_output_path(dir_ / "missing" / "out.json"), InputError);
  EXPECT_THROW(check_output_path(""), InputError);
  fs::create_symlink(dir_, dir_ / "to_dir");
  EXPECT_THROW(write_file_atomic(dir_ / "to_dir", "x"), InputError);
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "to_dir")));
}

TEST_F(Output, FifoIsWrittenInPlace) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  check_output_path(fifo);  // does not open it (that would wait for a reader)
  auto reader = std::async(std::launch::async, [&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    const std::string s = drain(fd);
    ::close(fd);
    return s;
  });
  write_file_atomic(fifo, kBig);
  EXPECT_EQ(reader.get(), kBig);
  EXPECT_TRUE(S_ISFIFO(lstat_mode(fifo)));
  EXPECT_EQ(temporaries_in(dir_), 0);
}

TEST_F(Output, SymlinkToAFifoWritesTheFifo) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink("pipe", dir_ / "out.json");
  auto reader = std::async(std::launch::async, [&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    const std::string s = drain(fd);
    ::close(fd);
    return s;
  });
  write_file_atomic(dir_ / "out.json", "through the link\n");
  EXPECT_EQ(reader.get(), "through the link\n");
  EXPECT_TRUE(S_ISLNK(lstat_mode(dir_ / "out.json")));
  EXPECT_TRUE(S_ISFIFO(lstat_mode(fifo)));
}

TEST_F(Output, DevNullStaysACharacterDevice) {
  ASSERT_TRUE(S_ISCHR(lstat_mode("/dev/null")));
  write_file_atomic("/dev/null", kBig);
  write_files_atomic({{"/dev/null", "a"}, {dir_ / "beside.json", "b"}});
  EXPECT_TRUE(S_ISCHR(lstat_mode("/dev/null")));
  EXPECT_EQ(read_all(dir_ / "beside.json"), "b");
}

TEST_F(Output, UnixSocketIsConnectedToAndWritten) {
  const fs::path sock = dir_ / "s";
  const int server = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(server, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock.string().size(), sizeof(addr.sun_path));
  std::strcpy(addr.sun_path, sock.c_str());
  ASSERT_EQ(::bind(server, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  auto reader = std::async(std::launch::async, [&] {
    const int c = ::accept(server, nullptr, nullptr);
    const std::string s = drain(c);
    ::close(c);
    return s;
  });
  write_file_atomic(sock, kBig);
  EXPECT_EQ(reader.get(), kBig);
  ::close(server);
  EXPECT_TRUE(S_ISSOCK(lstat_mode(sock)));
}

// A descriptor path is written as the descriptor: here the write end of a pipe.
TEST_F(Output, DescriptorPathWritesTheDescriptor) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  write_file_atomic("/proc/self/fd/" + std::to_string(fds[1]), "to the pipe\n");
  ::close(fds[1]);
  EXPECT_EQ(drain(fds[0]), "to the pipe\n");
  ::close(fds[0]);
}

// "-" is standard output: point descriptor 1 at a pipe for the call, then read it.
TEST_F(Output, DashIsStandardOutput) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  ASSERT_GE(saved, 0);
  ASSERT_EQ(::dup2(fds[1], STDOUT_FILENO), STDOUT_FILENO);
  ::close(fds[1]);
  write_files_atomic({{"-", "{\"on\": \"stdout\"}\n"}, {dir_ / "file.json", "{}\n"}});
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  EXPECT_EQ(drain(fds[0]), "{\"on\": \"stdout\"}\n");
  ::close(fds[0]);
  EXPECT_EQ(read_all(dir_ / "file.json"), "{}\n");
  EXPECT_FALSE(fs::exists(dir_ / "-"));
}

TEST(OutputNames, StandardOutputSpellings) {
  for (const char* p : {"-", "/dev/stdout", "/dev//stdout", "/dev/fd/1", "/proc/self/fd/1"}) {
    EXPECT_TRUE(is_standard_output(p)) << p;
  }
  for (const char* p : {"./-", "--", "/dev/stderr", "/dev/fd/10", "out.json", "", "/dev/null"}) {
    EXPECT_FALSE(is_standard_output(p)) << p;
  }
}

// Streams are written after the regular files are in place: when the FIFO's reader has the
// data, the file of the same set is already complete under its name.
TEST_F(Output, StreamsComeAfterTheRegularFiles) {
  const fs::path fifo = dir_ / "pipe";
  const fs::path file = dir_ / "trace.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto reader = std::async(std::launch::async, [&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char c = 0;
    const bool got = ::read(fd, &c, 1) == 1;  // the first byte: the writer has begun
    const std::string file_then = read_all(file);
    const std::string rest = drain(fd);
    ::close(fd);
    return std::make_pair(got, file_then);
  });
  write_files_atomic({{fifo, "json\n"}, {file, kBig}});
  const auto [got, file_then] = reader.get();
  EXPECT_TRUE(got);
  EXPECT_EQ(file_then, kBig);
}

// A regular file that cannot be written (no file can be created in /proc, not even by root)
// fails the set before any stream is opened: the FIFO's reader sees no writer, the other file
// of the set is not left, nor any temporary file.
TEST_F(Output, FailureBeforeTheStreamsWritesNoneOfThem) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int rd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(rd, 0);
  const fs::path ok = dir_ / "ok.json";
  try {
    write_files_atomic({{fifo, "stream\n"}, {ok, "file\n"}, {"/proc/cpmsim_output_test.csv", "x"}});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/cpmsim_output_test.csv: cannot write"),
              std::string::npos)
        << e.what();
  }
  char c;
  EXPECT_EQ(::read(rd, &c, 1), 0) << "the FIFO was written";  // 0: end of file, no writer
  ::close(rd);
  EXPECT_FALSE(fs::exists(ok));
  EXPECT_FALSE(fs::exists("/proc/cpmsim_output_test.csv"));
  EXPECT_EQ(temporaries_in(dir_), 0);
  EXPECT_TRUE(S_ISFIFO(lstat_mode(fifo)));
}

}  // namespace
}  // namespace cpmsim
