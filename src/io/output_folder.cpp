#include "exmo/io/output_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "exmo/core/error.hpp"

namespace exmo {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view staging_tag{".exmo-"};

//! `path` with no trailing separator, its symbolic links resolved, so that its name and its
//! parent are those of the folder itself.
fs::path resolved(fs::path path) {
  path = path.lexically_normal();
  if (!path.has_filename()) path = path.parent_path();
  if (path.empty()) path = ".";
  if (fs::is_symlink(path)) path = fs::canonical(path);
  return path;
}

fs::path parent_of(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

//! The hidden sibling `.NAME.exmo-PID` that `path` is written into first.
fs::path staging_path(const fs::path& path) {
  return parent_of(path) / fmt::format(".{}{}{}", path.filename().string(), staging_tag, getpid());
}

//! Removes the staging siblings of `path` that processes no longer running left behind.
void remove_stale_staging(const fs::path& path) {
  const std::string prefix = fmt::format(".{}{}", path.filename().string(), staging_tag);
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(parent_of(path), error)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    int pid = 0;
    const char* digits = name.data() + prefix.size();
    const auto [end, parsed] = std::from_chars(digits, name.data() + name.size(), pid);
    if (parsed != std::errc() || end != name.data() + name.size() || pid <= 0) continue;
    if (pid == getpid() || (kill(pid, 0) != 0 && errno == ESRCH)) {
      fs::remove_all(entry.path(), error);
    }
  }
}

//! The names in `directory` that exmo did not write, sorted.
std::vector<std::string> foreign_files(const fs::path& directory) {
  std::vector<std::string> foreign;
  for (const auto& entry : fs::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (!is_exmo_output(name)) foreign.push_back(entry.is_directory() ? name + "/" : name);
  }
  std::sort(foreign.begin(), foreign.end());
  return foreign;
}

//! `given` resolved, or a refusal of a folder that a run must not replace, since commit() puts
//! the new folder in its place whole: no name; the working folder or a folder above it (the
//! hidden folder beside it would lie inside what it carries over); a folder of someone else's.
fs::path replaceable(const fs::path& given) {
  const auto refuse = [&](const std::string& why) {
    throw Error(ErrorKind::Value,
                fmt::format("{}: a run replaces its output folder whole; name a new or empty "
                            "folder, or one exmo wrote (out/run, say)",
                            why),
                ErrorContext::in_file(given.string()));
  };
  if (given.empty()) refuse("no folder named");
  const fs::path directory = resolved(given);
  const fs::path target = fs::weakly_canonical(fs::absolute(directory));
  const fs::path here = fs::current_path();
  const auto [left, right] = std::mismatch(target.begin(), target.end(), here.begin(), here.end());
  if (left == target.end()) {
    refuse(right == here.end()
               ? fmt::format("{} is the working folder", given.string())
               : fmt::format("{} holds the working folder, {}", given.string(), here.string()));
  }
  if (!fs::is_directory(directory) || fs::exists(directory / output_marker)) return directory;
  const std::vector<std::string> foreign = foreign_files(directory);
  if (!foreign.empty()) {
    const std::size_t shown = std::min<std::size_t>(foreign.size(), 3);
    std::string names;
    for (std::size_t k = 0; k < shown; ++k) names += (k > 0 ? ", " : "") + foreign[k];
    if (foreign.size() > shown) names += fmt::format(" and {} more", foreign.size() - shown);
    refuse(fmt::format("{} holds files exmo did not write ({}) and no {}", given.string(), names,
                       output_marker));
  }
  return directory;
}

std::string reason() { return errno != 0 ? std::strerror(errno) : "an output error"; }

//! Writes `file` with `fill`, checked after its flush and its close; `shown` names it.
void write_checked(const fs::path& file, const fs::path& shown, const FileFiller& fill) {
  errno = 0;
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error(fmt::format("cannot create {}: {}", shown.string(), reason()));
  fill(out);
  out.flush();
  out.close();
  if (out.fail())
    throw std::runtime_error(fmt::format("cannot write {}: {}", shown.string(), reason()));
}

//! Exchanges two paths in one step; false when the file system cannot.
bool exchange(const fs::path& a, const fs::path& b) {
  return renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
}

}  // namespace

bool is_run_output(std::string_view file_name) {
  static constexpr std::array<std::string_view, 8> names{
      "setpoints.csv",   "summary.json", "report.html",  "trajectory.yaml",
      "trajectory.json", "tracking.csv", "metrics.json", "profile.csv"};
  return std::find(names.begin(), names.end(), file_name) != names.end();
}

bool is_exmo_output(std::string_view file_name) {
  return is_run_output(file_name) || file_name == "recording.csv" || file_name == "teach-in.yaml" ||
         file_name == output_marker;
}

OutputFolder::OutputFolder(fs::path directory) : directory_(replaceable(directory)) {
  if (fs::exists(directory_) && !fs::is_directory(directory_)) {
    throw std::runtime_error(fmt::format("{} is not a folder", directory_.string()));
  }
  fs::create_directories(parent_of(directory_));
  remove_stale_staging(directory_);
  staging_ = staging_path(directory_);
  fs::create_directory(staging_);
  try {
    write(std::string(output_marker), [](std::ostream& out) {
      out << "exmo wrote this folder. A later exmo plan, simulate or teach into it replaces what "
             "exmo wrote and keeps the rest.\n";
    });
  } catch (...) {  // no destructor runs for an object whose constructor threw
    std::error_code error;
    fs::remove_all(staging_, error);
    throw;
  }
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code error;
  fs::remove_all(staging_, error);
}

void OutputFolder::write(const std::string& name, const FileFiller& fill) {
  write_checked(staging_ / name, directory_ / name, fill);
}

void OutputFolder::commit() {
  if (!fs::exists(directory_)) {
    fs::rename(staging_, directory_);
    committed_ = true;
    return;
  }
  for (const auto& entry : fs::directory_iterator(directory_)) {
    const fs::path name = entry.path().filename();
    if (is_run_output(name.string()) || fs::exists(fs::symlink_status(staging_ / name))) continue;
    std::error_code linked;
    fs::copy(entry.path(), staging_ / name,
             fs::copy_options::recursive | fs::copy_options::create_hard_links |
                 fs::copy_options::copy_symlinks,
             linked);
    if (linked) {  // another file system below the folder: copied instead
      fs::remove_all(staging_ / name);
      fs::copy(entry.path(), staging_ / name,
               fs::copy_options::recursive | fs::copy_options::copy_symlinks);
    }
  }
  if (!exchange(staging_, directory_)) {
    // No atomic exchange here (an old kernel or file system): two renames, the old folder
    // kept under the staging name in between.
    const fs::path old = staging_.string() + ".old";
    fs::rename(directory_, old);
    fs::rename(staging_, directory_);
    fs::rename(old, staging_);
  }
  committed_ = true;
  std::error_code error;
  fs::remove_all(staging_, error);  // now the old folder
}

void write_file_atomically(const fs::path& target, const FileFiller& fill) {
  fs::path file = target;
  if (fs::is_symlink(file)) file = fs::canonical(file);
  if (fs::exists(file) && !fs::is_regular_file(file)) {
    write_checked(file, target, fill);
    return;
  }
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  remove_stale_staging(file);
  const fs::path staging = staging_path(file);
  try {
    write_checked(staging, target, fill);
    fs::rename(staging, file);
  } catch (...) {
    std::error_code error;
    fs::remove(staging, error);
    throw;
  }
}

}  // namespace exmo
