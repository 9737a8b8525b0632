#include "supercav/io.hpp"

#include "supercav/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace supercav {

namespace fs = std::filesystem;

namespace {

std::string system_reason(int error) { return std::strerror(error); }

[[noreturn]] void fail_io(const fs::path& path, std::string_view what, int error) {
  throw std::runtime_error(fmt::format("{}: {}: {}", path.string(), what, system_reason(error)));
}

[[noreturn]] void refuse_output(const fs::path& dir, std::string reason) {
  throw InputError("--out", dir.string(), std::move(reason));
}

// Reads everything from `fd`, refusing more than `limit` bytes.
bool read_all(int fd, std::string& text, std::size_t limit) {
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return false;
    if (got == 0) return true;
    if (text.size() + static_cast<std::size_t>(got) > limit) {
      errno = EFBIG;
      return false;
    }
    text.append(buffer, static_cast<std::size_t>(got));
  }
}

// Makes a rename or a new file in `dir` durable.
void sync_folder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail_io(dir, "cannot be opened", errno);
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  // Some file systems cannot sync a folder; the data itself is synced already.
  if (result != 0 && error != EINVAL) fail_io(dir, "fsync failed", error);
}

fs::path parent_of(const fs::path& target) {
  return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

bool is_known_file(const OutputFolderKind& kind, std::string_view name) {
  if (name == output_marker) return true;
  return std::any_of(kind.files.begin(), kind.files.end(), [&](std::string_view file) {
    // A staged replacement left by a killed process is ours too.
    return name == file || (name.starts_with(file) && name.substr(file.size()).starts_with(".tmp-"));
  });
}

// The file replace_file writes before it renames it onto `path`.
fs::path staging_name(const fs::path& path) { return fs::path(path).concat(fmt::format(".tmp-{}", ::getpid())); }

// The text of the folder's marker; nullopt without a readable marker file.
std::optional<std::string> marker_of(const fs::path& dir) {
  const fs::path marker = dir / output_marker;
  struct stat info {};
  if (::lstat(marker.c_str(), &info) != 0 || !S_ISREG(info.st_mode) || info.st_size > 4096) return std::nullopt;
  try {
    return read_file(marker);
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
}

}  // namespace

std::string read_input_file(const fs::path& file) {
  const auto refuse = [&](std::string reason) { throw InputError(file.string(), "file", std::move(reason)); };
  // Non-blocking, so that opening a pipe without a writer cannot hang.
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int error = errno;
    // "scenarios/paper" for scenarios/paper.toml.
    fs::path with_toml = file;
    with_toml += ".toml";
    std::error_code ignored;
    const bool hint = error == ENOENT && !file.has_extension() && fs::is_regular_file(with_toml, ignored);
    refuse(fmt::format("cannot be opened for reading: {}{}", system_reason(error),
                       hint ? fmt::format("; did you mean {}?", with_toml.string()) : std::string()));
  }
  struct stat info {};
  std::string text;
  std::string problem;
  if (::fstat(fd, &info) != 0) {
    problem = fmt::format("cannot be read: {}", system_reason(errno));
  } else if (S_ISDIR(info.st_mode)) {
    // A run or sweep folder keeps the file it ran; which command reads it is the reader's to know.
    problem = "is a folder, not a TOML file";
    for (const auto& [kept, what] : {std::pair{"scenario.toml", "the scenario of its run"},
                                     std::pair{"sweep.toml", "its sweep, resolved"}}) {
      std::error_code ignored;
      if (fs::is_regular_file(file / kept, ignored)) {
        problem += fmt::format("; it keeps {}, {}", (file / kept).string(), what);
        break;
      }
    }
  } else if (!S_ISREG(info.st_mode)) {
    problem = "is not a regular file";
  } else if (static_cast<std::size_t>(info.st_size) > max_input_bytes || !read_all(fd, text, max_input_bytes)) {
    problem = errno == EFBIG || static_cast<std::size_t>(info.st_size) > max_input_bytes
                  ? fmt::format("is larger than {} bytes, the limit for an input file", max_input_bytes)
                  : fmt::format("cannot be read: {}", system_reason(errno));
  }
  ::close(fd);
  if (!problem.empty()) refuse(std::move(problem));
  return text;
}

std::string read_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail_io(path, "cannot be opened for reading", errno);
  std::string text;
  const bool ok = read_all(fd, text, text.max_size());
  const int error = errno;
  ::close(fd);
  if (!ok) fail_io(path, "cannot be read", error);
  return text;
}

DiskFile::DiskFile(const fs::path& path, std::size_t keep_bytes) : path_(path.string()) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot be opened for writing", errno);
  struct stat info {};
  if (::fstat(fd_, &info) != 0) fail("cannot be opened for writing", errno);
  // Only a regular file has a length to cut (a device such as /dev/full has none).
  if (S_ISREG(info.st_mode) &&
      (::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0)) {
    fail("cannot be opened for writing", errno);
  }
}

DiskFile::DiskFile(DiskFile&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) { other.fd_ = -1; }

DiskFile::~DiskFile() {
  if (fd_ >= 0) ::close(fd_);
}

void DiskFile::append(std::string_view text) {
  while (!text.empty()) {
    const ssize_t written = ::write(fd_, text.data(), text.size());
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) fail("write failed", errno);
    text.remove_prefix(static_cast<std::size_t>(written));
  }
}

void DiskFile::start_sync() {
  // Only a hint (a pipe or device may refuse it), and without a wait, whose
  // error would be consumed here: sync() reports what fails.
  ::sync_file_range(fd_, 0, 0, SYNC_FILE_RANGE_WRITE);
}

void DiskFile::sync() {
  if (::fsync(fd_) != 0) fail("fsync failed", errno);
}

void DiskFile::fail(std::string_view what, int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  fail_io(path_, what, error);
}

void replace_file(const fs::path& path, std::string_view text) {
  const fs::path staging = staging_name(path);
  ::unlink(staging.c_str());  // whatever holds the name (a planted link, say) is not written through
  try {
    DiskFile(staging, 0).commit(text);
  } catch (...) {
    ::unlink(staging.c_str());
    throw;
  }
  if (::rename(staging.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(staging.c_str());
    fail_io(path, "cannot be replaced", error);
  }
  sync_folder(parent_of(path));
}

const OutputFolderKind& run_folder_kind() {
  // With the figures python3 -m supercav.plot draws into it (plot.py, FORMATS).
  static const OutputFolderKind kind{"supercav run folder (supercav simulate)\n",
                                     {"trajectory.csv", "planing_episodes.csv", "metrics.json", "scenario.toml",
                                      "run.mat", "run.h5", "trajectory.png", "controls.png", "trajectory.pdf",
                                      "controls.pdf", "trajectory.svg", "controls.svg"}};
  return kind;
}

const OutputFolderKind& sweep_folder_kind() {
  static const OutputFolderKind kind{"supercav sweep folder (supercav sweep)\n",
                                     {"sweep.toml", "results.csv", "summary.json", "results.h5", FolderLock::file_name}};
  return kind;
}

fs::path output_path(const fs::path& dir) {
  fs::path target = dir.lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "runs/x/" names runs/x
  if (target.empty() || target == "." || target == ".." || target.filename() == "..") {
    refuse_output(dir, "must name a folder to create or replace");
  }
  return target;
}

namespace {

// `path` itself if it exists, otherwise the closest folder above it that does.
fs::path nearest_existing(fs::path path) {
  std::error_code error;
  while (!fs::exists(path, error) && parent_of(path) != path) path = parent_of(path);
  return path;
}

// Refuses the output `target` of `option` before any run when this process
// cannot add entries to `folder`.
void require_writable(const fs::path& target, const fs::path& folder, std::string_view option = "--out") {
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw InputError(std::string(option), target.string(),
                     fmt::format("cannot be written: {}: {}", folder.string(), system_reason(errno)));
  }
}

// The first line of `path`, up to a limit (empty when it cannot be read).
std::string first_line_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  return line.size() > 4096 ? std::string() : line;
}

// Whether a staging folder that no process holds carries the marker of `kind`,
// or an empty marker: a run writes its marker only once it holds the lock, and
// syncs it with its other files, so an empty one is a run's whose machine went
// down first. A folder without a marker may be a run's between mkdir and lock.
bool marks_abandoned_staging(const fs::path& dir, const OutputFolderKind& kind) {
  const std::optional<std::string> marker = marker_of(dir);
  return marker && (marker->empty() || *marker == kind.marker_text);
}

// Removes the staging folders of `target` that killed runs left beside it
// (".NAME.tmp-PID" with the marker of `kind`, or an empty one) when no process holds their lock
// (a run holds its own until it ends, on any host that shares the folder) and
// they hold only files of `kind`. A folder whose lock cannot be taken is kept.
void remove_abandoned_staging(const fs::path& parent, const fs::path& target, const OutputFolderKind& kind) {
  const std::string prefix = fmt::format(".{}.tmp-", target.filename().string());
  std::vector<fs::path> candidates;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(parent, error)) {
    const std::string name = entry.path().filename().string();
    const std::string_view digits = std::string_view(name).substr(std::min(name.size(), prefix.size()));
    if (!name.starts_with(prefix) || digits.empty() ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    std::error_code kind_error;
    if (!entry.is_symlink(kind_error) && entry.is_directory(kind_error)) candidates.push_back(entry.path());
  }
  for (const fs::path& dir : candidates) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && marks_abandoned_staging(dir, kind)) {
      std::vector<fs::path> files;
      bool only_ours = true;
      std::error_code listing;
      for (const auto& entry : fs::directory_iterator(dir, listing)) {
        only_ours = only_ours && is_known_file(kind, entry.path().filename().string());
        files.push_back(entry.path());
      }
      if (!listing && only_ours) {
        for (const fs::path& file : files) ::unlink(file.c_str());
        ::rmdir(dir.c_str());
      }
    }
    ::close(fd);
  }
}

}  // namespace

OutputState check_output_folder(const fs::path& dir, const OutputFolderKind& kind) {
  struct stat info {};
  if (::lstat(dir.c_str(), &info) != 0) {
    if (errno != ENOENT) refuse_output(dir, fmt::format("cannot be examined: {}", system_reason(errno)));
    std::error_code error;
    if (const fs::path above = nearest_existing(parent_of(dir)); fs::is_directory(above, error)) {
      require_writable(dir, above);
    }
    return OutputState::absent;
  }
  if (S_ISLNK(info.st_mode)) refuse_output(dir, "is a symbolic link; supercav writes only into folders it created");
  if (!S_ISDIR(info.st_mode)) refuse_output(dir, "exists and is not a folder; supercav replaces only its own folders");
  std::vector<std::string> names;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(dir, error)) names.push_back(entry.path().filename().string());
  if (error) refuse_output(dir, fmt::format("cannot be listed: {}", error.message()));
  if (names.empty()) return OutputState::empty;
  if (const std::string marker = marker_of(dir).value_or(""); marker != kind.marker_text) {
    // A folder of the other command says which it is: "is a supercav run folder (supercav simulate), not ...".
    const auto named = [](std::string_view text) { return text.substr(0, text.find('\n')); };
    for (const OutputFolderKind* other : {&run_folder_kind(), &sweep_folder_kind()}) {
      if (marker == other->marker_text) {
        refuse_output(dir, fmt::format("is a {}, not a {}; choose another --out", named(marker),
                                       named(kind.marker_text)));
      }
    }
    refuse_output(dir, "is not empty and is not a supercav output folder; choose another --out");
  }
  std::vector<std::string> foreign;
  for (const std::string& name : names) {
    if (!is_known_file(kind, name)) foreign.push_back(name);
  }
  if (!foreign.empty()) {
    std::sort(foreign.begin(), foreign.end());
    refuse_output(dir, fmt::format("holds files that do not belong in it ({}); move them or choose another --out",
                                   fmt::join(foreign, ", ")));
  }
  return OutputState::ours;
}

void check_output_file(const fs::path& path, std::string_view option, bool replace, std::string_view first_line,
                       std::string_view what) {
  const auto refuse = [&](std::string reason) { throw InputError(std::string(option), path.string(), std::move(reason)); };
  if (path.empty() || !path.has_filename()) refuse("must name a file");
  const fs::path folder = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code error;
  if (!fs::is_directory(folder, error)) refuse(fmt::format("its folder {} does not exist", folder.string()));
  require_writable(path, folder, option);
  struct stat info {};
  if (::lstat(path.c_str(), &info) == 0) {
    if (S_ISLNK(info.st_mode)) refuse("is a symbolic link; supercav writes only files it creates");
    if (!S_ISREG(info.st_mode)) refuse("exists and is not a regular file");
    if (!replace) refuse("exists; pass --force to replace it, or choose another file");
    if (first_line_of(path) != first_line) {
      refuse(fmt::format("is not {} written by supercav; choose another file", what));
    }
  }
  // access() says yes to root for any folder, /proc's included: the staging
  // file that replace_file will write is tried, and removed.
  const fs::path staging = staging_name(path);
  ::unlink(staging.c_str());
  const int fd = ::open(staging.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0 && errno == EEXIST) refuse(fmt::format("cannot be written: {} is in the way", staging.string()));
  if (fd < 0) refuse(fmt::format("cannot be written: {}", system_reason(errno)));
  ::close(fd);
  ::unlink(staging.c_str());
}

fs::path checked_output_path(const fs::path& dir, const OutputFolderKind& kind, bool replace) {
  fs::path target = output_path(dir);
  if (const std::size_t length = target.filename().string().size(); length > max_run_folder_name) {
    refuse_output(dir, fmt::format("its name is {} bytes; a run folder's may have at most {} (its staging "
                                   "folder beside it adds 16 to the file system's {})",
                                   length, max_run_folder_name, max_folder_name));
  }
  const OutputState state = check_output_folder(target, kind);
  if (state == OutputState::ours && !replace) {
    refuse_output(target, "holds an earlier run; pass --force to replace it, or choose another --out");
  }
  // The folder is staged next to its place and renamed into it, an earlier one emptied.
  // (A finished sweep, by contrast, resumes on read-only media.)
  if (state != OutputState::absent) {
    require_writable(target, parent_of(target));
    require_writable(target, target);
  }
  return target;
}

StagedFolder::StagedFolder(const fs::path& dir, const OutputFolderKind& kind, bool replace)
    : target_(checked_output_path(dir, kind, replace)), kind_(kind) {
  const fs::path parent = parent_of(target_);
  staging_ = parent / fmt::format(".{}.tmp-{}", target_.filename().string(), ::getpid());
  std::error_code error;
  fs::create_directories(parent, error);
  if (error) refuse_output(target_, fmt::format("its parent folder cannot be created: {}", error.message()));
  // An unheld folder of this process's name (an earlier process's) goes with the others.
  remove_abandoned_staging(parent, target_, kind);
  if (::mkdir(staging_.c_str(), 0755) != 0) {
    refuse_output(target_, fmt::format("cannot be written: {}: {}", parent.string(), system_reason(errno)));
  }
  // Locked before the marker exists, so that no other run takes it for abandoned.
  staging_lock_ = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (staging_lock_ >= 0) ::flock(staging_lock_, LOCK_EX);
  create(output_marker).append(kind.marker_text);
}

StagedFolder::~StagedFolder() {
  files_.clear();  // closed before their folder goes: some network file systems keep an open file that is unlinked
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
  if (staging_lock_ >= 0) ::close(staging_lock_);
}

DiskFile& StagedFolder::create(std::string_view name) { return files_.emplace_back(staging_ / name, 0); }

void StagedFolder::commit() {
  // Every file's writing set going before waiting for any, so that the disk
  // takes them together rather than one wait after another (docs/speed.md).
  for (DiskFile& file : files_) file.start_sync();
  for (DiskFile& file : files_) file.sync();
  files_.clear();
  sync_folder(staging_);
  const OutputState state = check_output_folder(target_, kind_);
  if (state == OutputState::ours) {
    // One atomic exchange: a reader sees the earlier run or the new one, never neither.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      fail_io(target_, "cannot be replaced", errno);
    }
    committed_ = true;
    // staging_ now holds the earlier run: only files supercav wrote there.
    for (const auto& entry : fs::directory_iterator(staging_)) {
      if (is_known_file(kind_, entry.path().filename().string())) ::unlink(entry.path().c_str());
    }
    // Another run may have taken the emptied, unlocked folder for abandoned and removed it.
    if (::rmdir(staging_.c_str()) != 0 && errno != ENOENT) fail_io(staging_, "the earlier run cannot be removed", errno);
  } else {
    // An empty folder is replaced; a folder that appeared meanwhile is not.
    if (::rename(staging_.c_str(), target_.c_str()) != 0) fail_io(target_, "cannot be created", errno);
    committed_ = true;
  }
  sync_folder(parent_of(target_));
}

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path path = dir / file_name;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0 && (errno == EROFS || errno == EACCES)) return;  // nothing can write here
  if (fd_ < 0) fail_io(path, "cannot be opened", errno);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    std::string holder;
    try {
      holder = read_file(path);
    } catch (const std::runtime_error&) {
    }
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) fail_io(path, "cannot be locked", error);
    refuse_output(dir, fmt::format("is in use by {}; wait for it to finish or choose another --out",
                                   holder.empty() ? std::string("another process") : "process " + holder));
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    fail_io(path, "write failed", error);
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace supercav
