#include "cpmsim/study/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace cpmsim {

Progress::Progress(std::FILE* out, bool force)
    : out_(out), enabled_(out != nullptr && (force || isatty(fileno(out)) != 0)),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::begin(std::size_t total, std::string label) {
  std::lock_guard<std::mutex> lock(mutex_);
  total_ = total;
  done_ = 0;
  label_ = std::move(label);
  start_ = std::chrono::steady_clock::now();
  finished_ = false;
  if (enabled_) draw_locked(start_);
}

void Progress::set_total(std::size_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  total_ = std::max(total, done_);
  dirty_ = true;
}

void Progress::set_label(std::string label) {
  std::lock_guard<std::mutex> lock(mutex_);
  label_ = std::move(label);
  dirty_ = true;
  const auto now = std::chrono::steady_clock::now();
  if (enabled_ && now - last_ >= std::chrono::milliseconds(100)) draw_locked(now);
}

void Progress::advance(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  total_ = std::max(total_, done_);
  dirty_ = true;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done_ < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  draw_locked(now);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_ && drawn_) {
    if (dirty_) draw_locked(std::chrono::steady_clock::now());
    std::fputc('\n', out_);
    std::fflush(out_);
  }
}

std::size_t Progress::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

std::size_t Progress::total() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

std::string Progress::line() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return line_locked(std::chrono::steady_clock::now());
}

std::string Progress::line_locked(std::chrono::steady_clock::time_point now) const {
  constexpr int kWidth = 30;
  const double fraction =
      total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 0.0;
  const int filled = static_cast<int>(kWidth * fraction);
  std::string s = "  [";
  s.append(static_cast<std::size_t>(filled), '#');
  s.append(static_cast<std::size_t>(kWidth - filled), '.');
  char buf[96];
  std::snprintf(buf, sizeof buf, "] %3d%%  %zu/%zu", static_cast<int>(100.0 * fraction), done_,
                total_);
  s += buf;
  if (!label_.empty()) {
    constexpr std::size_t kMaxLabel = 48;
    s += "  ";
    s += label_.size() <= kMaxLabel ? label_ : label_.substr(0, kMaxLabel - 3) + "...";
  }
  if (done_ > 0 && done_ < total_) {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    std::snprintf(buf, sizeof buf, "  %.1f s left", left);
    s += buf;
  } else if (done_ >= total_ && total_ > 0) {
    std::snprintf(buf, sizeof buf, "  done in %.1f s",
                  std::chrono::duration<double>(now - start_).count());
    s += buf;
  }
  return s;
}

void Progress::draw_locked(std::chrono::steady_clock::time_point now) {
  last_ = now;
  drawn_ = true;
  dirty_ = false;
  // \033[K clears what a longer earlier line left.
  std::fprintf(out_, "\r%s\033[K", line_locked(now).c_str());
  std::fflush(out_);
}

}  // namespace cpmsim
