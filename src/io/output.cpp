#include "cpmsim/io/output.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

namespace fs = std::filesystem;

// How an output path is written (see output.hpp).
enum class Kind {
  file,        // new or regular file: temporary file beside it, then a rename
  stream,      // character device or FIFO: opened and written in place
  socket,      // Unix socket: connected to and written
  descriptor,  // one of this process's file descriptors ("-", /dev/stdout, /dev/fd/N)
};

struct Destination {
  fs::path requested;  // as given, for messages
  fs::path target;     // where the bytes go: the final target of a chain of links
  Kind kind = Kind::file;
  int fd = -1;          // Kind::descriptor
  bool replaces = false;  // Kind::file: a regular file is there now
  mode_t mode = 0;        // its permissions, kept by the replacement

  std::string name() const {
    if (requested == "-") return "standard output (-)";
    if (target == requested || kind == Kind::descriptor) return requested.string();
    return fmt::format("{} (a link to {})", requested.string(), target.string());
  }
  [[noreturn]] void fail(const std::string& reason) const {
    throw InputError(fmt::format("{}: cannot write: {}", name(), reason));
  }
};

// The file descriptor a path names by itself, without a look at the file system: "-" is
// standard output; /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N are written as the
// descriptor (as a shell does), not reopened or replaced.
std::optional<int> descriptor_of(const fs::path& path) {
  const std::string s = path.string();
  if (s == "-") return STDOUT_FILENO;
  const std::string p = path.lexically_normal().string();
  if (p == "/dev/stdout") return STDOUT_FILENO;
  if (p == "/dev/stderr") return STDERR_FILENO;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string pre(prefix);
    if (p.size() > pre.size() && p.size() <= pre.size() + 9 && p.compare(0, pre.size(), pre) == 0 &&
        p.find_first_not_of("0123456789", pre.size()) == std::string::npos) {
      return std::stoi(p.substr(pre.size()));
    }
  }
  return std::nullopt;
}

// Follows the links of path's last component to what it finally names and says how to write
// there. Throws InputError for what cannot be written (a directory, a block device, a missing
// folder, a loop of links).
Destination resolve(const fs::path& path) {
  if (path.empty()) throw InputError("output path is empty");
  Destination d;
  d.requested = path;
  d.target = path;
  constexpr int kMaxLinks = 40;  // as the kernel's ELOOP limit
  for (int hops = 0;; ++hops) {
    if (const std::optional<int> fd = descriptor_of(d.target)) {
      d.kind = Kind::descriptor;
      d.fd = *fd;
      return d;
    }
    struct stat st {};
    if (::lstat(d.target.c_str(), &st) != 0) {
      const int err = errno;
      const fs::path dir = d.target.has_parent_path() ? d.target.parent_path() : fs::path(".");
      if (err == ENOENT || err == ENOTDIR) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) {
          d.fail(fs::exists(dir, ec) ? fmt::format("{} is not a folder", dir.string())
                                     : fmt::format("folder {} does not exist", dir.string()));
        }
        if (err == ENOTDIR) d.fail(std::strerror(err));
        if (!d.target.has_filename()) d.fail("expected a file name, not a folder");
        d.kind = Kind::file;  // a new file (a dangling link's target is created)
        return d;
      }
      d.fail(std::strerror(err));
    }
    if (S_ISLNK(st.st_mode)) {
      if (hops == kMaxLinks) d.fail(std::strerror(ELOOP));
      std::error_code ec;
      const fs::path next = fs::read_symlink(d.target, ec);
      if (ec) d.fail(ec.message());
      d.target = next.is_absolute() || !d.target.has_parent_path() ? next
                                                                    : d.target.parent_path() / next;
      continue;
    }
    if (S_ISDIR(st.st_mode)) {
      throw InputError(fmt::format("{}: is a directory, expected a file name to write", d.name()));
    }
    if (S_ISBLK(st.st_mode)) {
      throw InputError(fmt::format("{}: is a block device; outputs are not written onto disks",
                                   d.name()));
    }
    if (S_ISREG(st.st_mode)) {
      d.kind = Kind::file;
      d.replaces = true;
      d.mode = st.st_mode & 07777;
    } else if (S_ISSOCK(st.st_mode)) {
      d.kind = Kind::socket;
    } else {
      d.kind = Kind::stream;  // character device, FIFO
    }
    return d;
  }
}

// Writes all of content to fd (restarting after signals, waiting while a non-blocking
// descriptor is full); returns 0 or the errno of the failure.
int write_all(int fd, const std::string& content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        pollfd pfd{fd, POLLOUT, 0};
        ::poll(&pfd, 1, -1);
        continue;
      }
      return errno;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

// Writes content to a new temporary file beside d.target and returns its name.
fs::path write_temporary(const Destination& d, const std::string& content) {
  const fs::path dir = d.target.has_parent_path() ? d.target.parent_path() : fs::path(".");
  std::random_device rd;
  for (int attempt = 0;; ++attempt) {
    const fs::path tmp = dir / fmt::format(".{}.tmp-{:08x}", d.target.filename().string(),
                                           static_cast<unsigned>(rd()));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST && attempt < 100) continue;
      d.fail(std::strerror(errno));
    }
    if (d.replaces) (void)::fchmod(fd, d.mode);
    int err = write_all(fd, content);
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) {
      ::unlink(tmp.c_str());
      d.fail(std::strerror(err));
    }
    return tmp;
  }
}

// Writes content to a stream, a socket or a descriptor, in place.
void write_in_place(const Destination& d, const std::string& content) {
  if (d.kind == Kind::descriptor) {
    std::fflush(d.fd == STDERR_FILENO ? stderr : stdout);
    if (const int err = write_all(d.fd, content)) d.fail(std::strerror(err));
    return;
  }
  int fd = -1;
  if (d.kind == Kind::socket) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string s = d.target.string();
    if (s.size() >= sizeof(addr.sun_path)) d.fail("socket path too long to connect to");
    std::memcpy(addr.sun_path, s.c_str(), s.size() + 1);
    fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) d.fail(std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
      const int err = errno;
      ::close(fd);
      d.fail(std::strerror(err));
    }
  } else {
    fd = ::open(d.target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) d.fail(std::strerror(errno));
  }
  int err = write_all(fd, content);
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) d.fail(std::strerror(err));
}

}  // namespace

void check_output_path(const fs::path& path) { (void)resolve(path); }

bool is_standard_output(const fs::path& path) {
  const std::optional<int> fd = descriptor_of(path);
  return fd && *fd == STDOUT_FILENO;
}

void write_files_atomic(const std::vector<std::pair<fs::path, std::string>>& files) {
  std::vector<Destination> dest;
  for (const auto& f : files) dest.push_back(resolve(f.first));
  // Regular files: every temporary file, then the renames.
  std::vector<std::size_t> regular;
  std::vector<fs::path> temps;
  std::error_code ec;
  try {
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (dest[i].kind != Kind::file) continue;
      temps.push_back(write_temporary(dest[i], files[i].second));
      regular.push_back(i);
    }
  } catch (...) {
    for (const fs::path& t : temps) fs::remove(t, ec);
    throw;
  }
  for (std::size_t k = 0; k < regular.size(); ++k) {
    const Destination& d = dest[regular[k]];
    fs::rename(temps[k], d.target, ec);
    if (ec) {
      const std::string reason = ec.message();
      for (std::size_t j = k; j < temps.size(); ++j) fs::remove(temps[j], ec);
      for (std::size_t j = 0; j < k; ++j) fs::remove(dest[regular[j]].target, ec);
      d.fail(reason);
    }
  }
  // Then the streams, in order.
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (dest[i].kind != Kind::file) write_in_place(dest[i], files[i].second);
  }
}

void write_file_atomic(const fs::path& path, const std::string& content) {
  write_files_atomic({{path, content}});
}

const std::string& joint_force_columns() {
  static const std::string columns = [] {
    std::string c;
    for (const char joint : {'A', 'M', 'B'}) {
      for (int limb = 1; limb <= 3; ++limb) {
        for (const char axis : {'x', 'y', 'z'}) c += fmt::format(",F{}{}_{}", joint, limb, axis);
      }
    }
    return c;
  }();
  return columns;
}

void append_joint_forces_csv(std::string& line, const JointForces& f) {
  auto out = std::back_inserter(line);
  const auto n = [](double x) { return x == 0.0 ? 0.0 : x; };
  for (const Eigen::Matrix3d* m : {&f.A, &f.M, &f.B}) {
    for (int i = 0; i < 3; ++i) {
      fmt::format_to(out, ",{},{},{}", n((*m)(0, i)), n((*m)(1, i)), n((*m)(2, i)));
    }
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + '"';
}

std::string trace_to_csv(const Trace& tr) { return trace_to_csv(tr, nullptr); }

std::string trace_to_csv(const Trace& tr, const std::vector<JointForces>* joint_forces) {
  if (joint_forces != nullptr && joint_forces->size() != tr.size()) {
    throw std::invalid_argument("trace_to_csv: one JointForces a sample is needed");
  }
  std::string s =
      "t,x,y,z,vx,vy,vz,x_d,y_d,z_d,vx_d,vy_d,vz_d,e_x,e_y,e_z,edot_x,edot_y,edot_z,F_x,F_y,F_z,"
      "th11,th12,th21,th22,th31,th32,sat_x,sat_y,sat_z,F_req_x,F_req_y,F_req_z,F_fric_x,F_fric_y,"
      "F_fric_z,ax_d,ay_d,az_d,x_s,y_s,z_s,vx_s,vy_s,vz_s";
  // The control law's internal state (the adaptive law's estimates), only when it has one.
  for (const std::string& name : tr.state_names) s += "," + name;
  if (joint_forces != nullptr) s += joint_force_columns();
  s += "\n";
  const std::size_t ns = tr.state_names.size();
  s.reserve(s.size() + tr.size() * (780 + 24 * ns + (joint_forces != nullptr ? 27 * 24 : 0)));
  auto out = std::back_inserter(s);
  // -0 (e.g. -sin(0) in a desired velocity) is written as 0: the same value, one spelling.
  const auto n = [](double x) { return x == 0.0 ? 0.0 : x; };
  const auto v3 = [&out, &n](const Eigen::Vector3d& v) {
    fmt::format_to(out, ",{},{},{}", n(v.x()), n(v.y()), n(v.z()));
  };
  for (std::size_t k = 0; k < tr.size(); ++k) {
    fmt::format_to(out, "{}", n(tr.t[k]));
    v3(tr.q[k]);
    v3(tr.qd[k]);
    v3(tr.q_des[k]);
    v3(tr.qd_des[k]);
    v3(tr.e[k]);
    v3(tr.edot[k]);
    v3(tr.force[k]);
    const PassiveAngles& a = tr.angles[k];
    for (int i = 0; i < 3; ++i) fmt::format_to(out, ",{},{}", n(a.theta1[i]), n(a.theta2[i]));
    const auto& sat = tr.saturated[k];
    fmt::format_to(out, ",{},{},{}", int(sat[0]), int(sat[1]), int(sat[2]));
    v3(tr.requested[k]);
    v3(tr.friction[k]);
    v3(tr.qdd_des[k]);
    v3(tr.q_sensed[k]);
    v3(tr.qd_sensed[k]);
    for (std::size_t i = 0; i < ns && tr.state.size() >= (k + 1) * ns; ++i) {
      fmt::format_to(out, ",{}", n(tr.state_at(k, i)));
    }
    if (joint_forces != nullptr) append_joint_forces_csv(s, (*joint_forces)[k]);
    fmt::format_to(out, "\n");
  }
  return s;
}

}  // namespace cpmsim
