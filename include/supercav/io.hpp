#pragma once
/// Files and folders on disk: bounded reading of inputs, fsync'ed atomic writes,
/// and the output folders supercav owns (docs/robustness.md).
///
/// supercav never deletes or replaces anything it did not write: an output folder
/// carries a marker file, and only a folder with the marker (and no files besides
/// the ones supercav writes there) may be replaced or resumed.

#include <cstddef>
#include <deque>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// Largest scenario or sweep file read, bytes. A resolved scenario is about 2 kB.
inline constexpr std::size_t max_input_bytes = std::size_t{1} << 20;

/// The whole text of an input file (scenario, sweep). Throws InputError(file,
/// "file", reason) when it cannot be opened (the system's reason), is not a
/// regular file (a folder, a device, a pipe) or is larger than max_input_bytes.
std::string read_input_file(const std::filesystem::path& file);

/// The whole text of a file supercav wrote (results.csv, sweep.toml). Throws
/// std::runtime_error "path: reason" with the system's reason.
std::string read_file(const std::filesystem::path& path);

/// A file opened for appending. append() writes through to the kernel;
/// start_sync() sets the disk writing it without waiting, and sync() waits until
/// everything appended is on disk. Errors throw std::runtime_error
/// "path: what: the system's reason" ("No space left on device").
class DiskFile {
 public:
  /// Opens (creating) `path`, cuts it to its first `keep_bytes` bytes and
  /// positions at the end.
  DiskFile(const std::filesystem::path& path, std::size_t keep_bytes);
  DiskFile(DiskFile&& other) noexcept;
  DiskFile(const DiskFile&) = delete;
  DiskFile& operator=(const DiskFile&) = delete;
  DiskFile& operator=(DiskFile&&) = delete;
  ~DiskFile();

  void append(std::string_view text);
  void start_sync();
  void sync();
  /// append(text), then sync(): a killed (or powered-off) process keeps every
  /// commit that returned.
  void commit(std::string_view text) {
    append(text);
    sync();
  }

 private:
  [[noreturn]] void fail(std::string_view what, int error);
  std::string path_;
  int fd_ = -1;
};

/// Replaces `path` by `text` in one rename after the text is on disk, then
/// syncs the folder, so a reader (or a crash) sees the old file or the new one.
void replace_file(const std::filesystem::path& path, std::string_view text);

/// What an output folder holds. The marker file's text names the kind, and
/// `files` are the names supercav may write there.
struct OutputFolderKind {
  std::string_view marker_text;
  std::vector<std::string_view> files;
};

/// A run folder of `supercav simulate`: trajectory.csv, metrics.json, scenario.toml
/// (or run.mat / run.h5 with scenario.toml).
const OutputFolderKind& run_folder_kind();
/// A sweep folder: sweep.toml, results.csv, summary.json and the lock file.
const OutputFolderKind& sweep_folder_kind();

/// Name of the marker file in every output folder.
inline constexpr std::string_view output_marker = ".supercav";

/// What is at an output path.
enum class OutputState {
  absent,  ///< nothing: the folder will be created
  empty,   ///< an empty folder
  ours,    ///< a supercav output folder of the expected kind
};

/// Longest name a folder may have on most file systems, bytes (NAME_MAX).
inline constexpr std::size_t max_folder_name = 255;
/// Longest name a run folder may have, bytes: it is staged beside its place as
/// ".NAME.tmp-PID", 16 bytes longer (a process id has at most 10 digits). A
/// sweep folder is written in place and may have max_folder_name.
inline constexpr std::size_t max_run_folder_name = max_folder_name - 16;

/// `dir` without a trailing slash; throws InputError("--out", dir, ...) for an
/// empty path, ".", ".." or a path ending in "..".
std::filesystem::path output_path(const std::filesystem::path& dir);

/// Checks that supercav may write `dir` as an output folder of `kind`. Throws
/// InputError("--out", dir, reason) for a symbolic link, a file or device, a
/// folder without the marker (or of another kind), and a marked folder that
/// holds files supercav does not write there. Never writes.
OutputState check_output_folder(const std::filesystem::path& dir, const OutputFolderKind& kind);

/// Checks the one file an `option` such as --bode names, before any work: its
/// folder exists and can be written, and at `path` there is nothing or, with
/// `replace`, a regular file whose first line is `first_line` (`what`, a file
/// supercav wrote). Throws InputError(option, path, reason). Once those pass,
/// it creates and removes the staging file that replace_file writes beside
/// `path` (access() lets root pass anywhere); it writes nothing else.
void check_output_file(const std::filesystem::path& path, std::string_view option, bool replace,
                       std::string_view first_line, std::string_view what);

/// output_path(dir) after check_output_folder, for a folder that StagedFolder
/// writes: a name longer than max_run_folder_name is refused, and an earlier
/// folder of `kind` is accepted only with `replace`, otherwise InputError names
/// --force. Never writes.
std::filesystem::path checked_output_path(const std::filesystem::path& dir, const OutputFolderKind& kind,
                                          bool replace);

/// A new output folder built beside its target and moved into place whole:
/// files are written into a hidden staging folder, and commit() syncs them and
/// renames the staging folder onto the target (exchanging it with an earlier
/// run folder, which is then removed). Without commit() the staging folder is
/// removed and the target is untouched.
class StagedFolder {
 public:
  /// Checks `dir` (checked_output_path) and creates the staging folder with the
  /// marker, locked for as long as this object owns it; staging folders of the
  /// same target that no process holds (killed runs) are removed first.
  StagedFolder(const std::filesystem::path& dir, const OutputFolderKind& kind, bool replace);
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  ~StagedFolder();

  /// A new file `name` (one of kind.files) in the staging folder, to append to;
  /// the folder keeps it open, and the reference valid, until commit().
  DiskFile& create(std::string_view name);
  /// Syncs the files and the staging folder and moves it onto the target.
  void commit();
  /// The target folder.
  const std::filesystem::path& path() const { return target_; }

 private:
  std::filesystem::path target_, staging_;
  const OutputFolderKind& kind_;
  std::deque<DiskFile> files_;  // a deque: create() hands out references that must stay valid
  bool committed_ = false;
  int staging_lock_ = -1;  // flock on the staging folder while this run owns it
};

/// An exclusive lock on an output folder (flock on its lock file, which holds
/// the holder's process id), released when the object is destroyed or the
/// process ends. On read-only media no lock is taken: nothing can write there.
class FolderLock {
 public:
  /// Throws InputError("--out", dir, "is in use by process N ...") when another
  /// process holds the lock.
  explicit FolderLock(const std::filesystem::path& dir);
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  /// Name of the lock file in a locked folder.
  static constexpr std::string_view file_name = ".supercav-lock";

 private:
  int fd_ = -1;
};

}  // namespace supercav
