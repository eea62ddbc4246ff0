// Outputs written whole or not at all (docs/formats.md "Outputs"): a folder of files is written
// into a hidden folder beside it and exchanged with it in one step; a single file is written
// beside itself and renamed over it. Every write is checked after its flush and close, so that
// a full disk is an error rather than a cut file.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace exmo {

//! Fills one output file.
using FileFiller = std::function<void(std::ostream&)>;

//! The files a plan or a simulation writes into its folder (setpoints.csv, summary.json,
//! report.html, trajectory.yaml or .json, tracking.csv, metrics.json, a grade's profile.csv): an
//! earlier run's that a new run does not write are removed, whatever else the folder holds is
//! kept.
bool is_run_output(std::string_view file_name);

//! The hidden file every folder of outputs holds, `.exmo-output`: it marks the folder as exmo's,
//! so that a later run may replace it.
inline constexpr std::string_view output_marker{".exmo-output"};

//! Whether exmo writes a file of this name into a folder of outputs: a run output, teach's
//! recording.csv and teach-in.yaml, or the marker.
bool is_exmo_output(std::string_view file_name);

//! A folder of outputs put in place whole by commit(). Until then the files go into a hidden
//! folder beside `directory`, `.NAME.exmo-PID`, which is removed if commit() is never reached
//! (or by a later run into the same folder, if this process was killed).
class OutputFolder {
 public:
  //! Creates the hidden folder (and `directory`'s parents), with the marker in it; throws
  //! std::filesystem_error. Before anything is written it refuses, with an exmo::Error of kind
  //! `value`, a folder that a run must not replace: an empty name, the working folder or a folder
  //! above it, or an existing folder that holds files exmo did not write (one that holds the
  //! marker, or only files exmo writes, is exmo's, and the user's files in it are kept).
  explicit OutputFolder(std::filesystem::path directory);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  //! Writes `name` with `fill`; throws std::runtime_error naming the file in `directory` and
  //! the system's reason when it cannot be created or any write, its flush or its close fails.
  void write(const std::string& name, const FileFiller& fill);

  //! Puts the folder in place: what `directory` held that is neither written now nor a run
  //! output is carried over (hard links, so nothing is copied), then the two folders are
  //! exchanged atomically (renameat2 RENAME_EXCHANGE) and the old one removed. A process killed
  //! at any point leaves either the old folder or the new one at `directory`, whole.
  void commit();

 private:
  std::filesystem::path directory_, staging_;
  bool committed_{false};
};

//! Writes one file whole: into `.NAME.exmo-PID` beside it, checked, then renamed over it. A path
//! that is not a regular file (a device, a pipe: /dev/stdout) is written in place, checked the
//! same way. Throws std::runtime_error naming the file and the reason.
void write_file_atomically(const std::filesystem::path& file, const FileFiller& fill);

}  // namespace exmo
