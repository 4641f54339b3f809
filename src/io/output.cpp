#include "cpmsim/io/output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

void check_output_path(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw InputError("output path is empty");
  if (fs::is_directory(path, ec)) {
    throw InputError(fmt::format("{}: is a directory, expected a file name to write", path.string()));
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("{}: cannot write: folder {} does not exist", path.string(),
                                 dir.string()));
  }
}

namespace {

// Writes content to a new temporary file beside path and returns its name.
std::filesystem::path write_temporary(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  check_output_path(path);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::random_device rd;
  const fs::path tmp =
      dir / fmt::format(".{}.tmp-{:08x}", path.filename().string(), static_cast<unsigned>(rd()));
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw InputError(fmt::format("{}: cannot write: {}", path.string(), std::strerror(errno)));
  }
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.flush();
  if (!out) {
    const std::string reason = std::strerror(errno);
    out.close();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError(fmt::format("{}: cannot write: {}", path.string(), reason));
  }
  return tmp;
}

}  // namespace

void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  namespace fs = std::filesystem;
  std::vector<fs::path> temps;
  std::error_code ec;
  try {
    for (const auto& [path, content] : files) temps.push_back(write_temporary(path, content));
  } catch (...) {
    for (const fs::path& t : temps) fs::remove(t, ec);
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    fs::rename(temps[i], files[i].first, ec);
    if (ec) {
      const std::string reason = ec.message();
      for (std::size_t j = i; j < temps.size(); ++j) fs::remove(temps[j], ec);
      for (std::size_t j = 0; j < i; ++j) fs::remove(files[j].first, ec);
      throw InputError(fmt::format("{}: cannot write: {}", files[i].first.string(), reason));
    }
  }
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  write_files_atomic({{path, content}});
}

std::string trace_to_csv(const Trace& tr) {
  std::string s =
      "t,x,y,z,vx,vy,vz,x_d,y_d,z_d,vx_d,vy_d,vz_d,e_x,e_y,e_z,edot_x,edot_y,edot_z,F_x,F_y,F_z,"
      "th11,th12,th21,th22,th31,th32,sat_x,sat_y,sat_z,F_req_x,F_req_y,F_req_z\n";
  s.reserve(s.size() + tr.size() * 520);
  auto out = std::back_inserter(s);
  const auto v3 = [&out](const Eigen::Vector3d& v) {
    fmt::format_to(out, ",{},{},{}", v.x(), v.y(), v.z());
  };
  for (std::size_t k = 0; k < tr.size(); ++k) {
    fmt::format_to(out, "{}", tr.t[k]);
    v3(tr.q[k]);
    v3(tr.qd[k]);
    v3(tr.q_des[k]);
    v3(tr.qd_des[k]);
    v3(tr.e[k]);
    v3(tr.edot[k]);
    v3(tr.force[k]);
    const PassiveAngles& a = tr.angles[k];
    for (int i = 0; i < 3; ++i) fmt::format_to(out, ",{},{}", a.theta1[i], a.theta2[i]);
    const auto& sat = tr.saturated[k];
    fmt::format_to(out, ",{},{},{}", int(sat[0]), int(sat[1]), int(sat[2]));
    v3(tr.requested[k]);
    fmt::format_to(out, "\n");
  }
  return s;
}

}  // namespace cpmsim
