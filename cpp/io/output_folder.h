// Output folders and files that are written whole or not at all and never
// remove anything this tool did not write.  Every command of both front ends
// (the Python `defocusmatte` and the C++ `defocusmatte-cli`) writes through
// these functions.
//
// A folder output is staged in a hidden sibling folder (".NAME.staging-XXXXXX",
// same file system) and moved into place at the end.  The destination may be
//   - absent: the staged folder is renamed to it;
//   - an empty folder: the staged folder replaces it (rename(2) replaces an
//     empty folder, never a non-empty one);
//   - a previous output of this tool, only with `overwrite`: it holds the
//     manifest kManifestName and nothing the manifest does not list.  The
//     staged folder is exchanged with it atomically (renameat2 RENAME_EXCHANGE,
//     or two renames where the file system lacks it) and then the previous
//     output's listed files are removed;
//   - a previous output of the same kind, with `resume` (video): written in place.
// Anything else is refused with std::invalid_argument (a one-line reason) by
// CheckOutputFolder, which the commands call before any work: a file, a folder
// holding files this tool did not write, the working folder or one above it,
// a folder that holds one of the inputs, a missing or unwritable parent.
#pragma once

#include <string>
#include <vector>

namespace dm {

// The manifest's file name inside every output folder.  Its first line is
// "defocusmatte-output KIND", each further line a glob pattern (fnmatch with
// FNM_PATHNAME, relative to the folder) of files the tool wrote there.
inline constexpr const char* kManifestName = ".defocusmatte-output";

struct OutputFolderOptions {
  std::string kind = "matte";        // what the folder holds (matte, scene, demo, video, ...)
  std::vector<std::string> owned;    // glob patterns of the files the command writes
  std::vector<std::string> inputs;   // files the command reads: the folder may not hold them
  bool overwrite = false;            // replace a previous output of this tool
  bool resume = false;               // write into a previous output of the same kind in place
};

// What the destination is now, as CheckOutputFolder classifies it.
enum class OutputState {
  kAbsent,    // does not exist: will be created
  kEmpty,     // an empty folder: will be replaced
  kPrevious,  // a previous output (overwrite or resume given)
};

// Checks that `dest` may receive the output; throws std::invalid_argument
// with a one-line reason (naming the path and what to do) otherwise.
OutputState CheckOutputFolder(const std::string& dest, const OutputFolderOptions& options);

// A staged folder output.  The constructor checks `dest` (CheckOutputFolder)
// and creates the staging folder (permissions from the process umask); the
// destructor removes the staging folder unless Commit succeeded.
class StagedOutputFolder {
 public:
  StagedOutputFolder(std::string dest, OutputFolderOptions options);
  ~StagedOutputFolder();
  StagedOutputFolder(const StagedOutputFolder&) = delete;
  StagedOutputFolder& operator=(const StagedOutputFolder&) = delete;

  // Where the command writes its files (absolute).
  const std::string& path() const { return staging_; }
  // The destination (absolute, symbolic links resolved).
  const std::string& dest() const { return dest_; }
  // Writes the manifest, checks `dest` again and moves the staged folder into
  // place.  Throws std::invalid_argument if `dest` may no longer be replaced
  // (it changed during the run); `dest` is then untouched.
  void Commit();
  // Removes the staging folder now (also done by the destructor).
  void Discard();

 private:
  std::string dest_, staging_;
  OutputFolderOptions options_;
  bool done_ = false;
};

// Opens `dest` for writing in place (video: frames land one by one): creates
// it (or takes an empty folder, or a previous output of the same kind with
// `resume`) and writes its manifest first.  With `overwrite` and a previous
// output, the caller must stage instead (StagedOutputFolder); this refuses.
// Returns the absolute destination.
std::string OpenOutputFolder(const std::string& dest, const OutputFolderOptions& options);

// Checks a single-file output: its folder exists and is writable, it is not a
// folder, not one of `inputs`, and an existing file is replaced only with
// `overwrite`.  Throws std::invalid_argument otherwise.  Image writers then
// write to a temporary name and rename.
void CheckOutputFile(const std::string& dest, const std::vector<std::string>& inputs, bool overwrite);

// The file mode bits a new file gets from the process umask (e.g. 0644).
unsigned DefaultFileMode();

}  // namespace dm
