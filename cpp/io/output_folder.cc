#include "io/output_folder.h"

#include <fcntl.h>
#include <fnmatch.h>
#include <linux/fs.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/check.h"

#ifndef RENAME_EXCHANGE
#define RENAME_EXCHANGE (1 << 1)
#endif

namespace dm {
namespace {

namespace fs = std::filesystem;

fs::path Resolve(const std::string& path) {
  DM_CHECK(!path.empty(), "the output path is empty");
  std::error_code error;
  fs::path resolved = fs::weakly_canonical(fs::absolute(path), error);
  DM_CHECK(!error, "cannot resolve the output path '" << path << "': " << error.message());
  return resolved;
}

// Whether `inner` is `outer` or lies below it (both resolved).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

struct Manifest {
  bool present = false;
  std::string kind;
  std::vector<std::string> patterns;
};

Manifest ReadManifest(const fs::path& folder) {
  Manifest manifest;
  std::ifstream in(folder / kManifestName);
  if (!in) return manifest;
  std::string line;
  if (!std::getline(in, line)) return manifest;
  const std::string tag = "defocusmatte-output ";
  if (line.rfind(tag, 0) != 0) return manifest;
  manifest.present = true;
  manifest.kind = line.substr(tag.size());
  while (std::getline(in, line))
    if (!line.empty()) manifest.patterns.push_back(line);
  return manifest;
}

bool Matches(const std::string& pattern, const std::string& relative) {
  return fnmatch(pattern.c_str(), relative.c_str(), FNM_PATHNAME) == 0;
}

// Whether a folder at `relative` may hold files of `patterns` (a pattern's
// leading components match it).
bool MatchesFolder(const std::vector<std::string>& patterns, const std::string& relative) {
  const size_t depth = std::count(relative.begin(), relative.end(), '/') + 1;
  for (const std::string& pattern : patterns) {
    size_t cut = 0, seen = 0;
    while (seen < depth && (cut = pattern.find('/', cut)) != std::string::npos) ++seen, ++cut;
    if (seen == depth && Matches(pattern.substr(0, cut - 1), relative)) return true;
  }
  return false;
}

// The first entry under `folder` (relative) that no pattern owns, or "".
std::string FirstForeignEntry(const fs::path& folder, const std::vector<std::string>& patterns) {
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(folder, error); !error && it != fs::end(it);
       it.increment(error)) {
    const std::string relative = fs::relative(it->path(), folder).string();
    if (relative == kManifestName) continue;
    const bool folder_entry = it->is_directory() && !it->is_symlink();
    bool owned = false;
    if (folder_entry) {
      owned = MatchesFolder(patterns, relative);
      if (!owned) return relative;
    } else {
      for (const std::string& pattern : patterns) owned = owned || Matches(pattern, relative);
      if (!owned) return relative;
    }
  }
  DM_CHECK(!error, "cannot list '" << folder.string() << "': " << error.message());
  return "";
}

bool IsEmptyFolder(const fs::path& folder) {
  std::error_code error;
  const bool empty = fs::is_empty(folder, error);
  DM_CHECK(!error, "cannot read the output folder '" << folder.string() << "': " << error.message());
  return empty;
}

void CheckWritable(const fs::path& folder, const fs::path& dest) {
  DM_CHECK(fs::exists(folder), "cannot create '" << dest.string() << "': '" << folder.string()
                                                  << "' does not exist");
  DM_CHECK(fs::is_directory(folder), "cannot create '" << dest.string() << "': '" << folder.string()
                                                        << "' is not a folder");
  DM_CHECK(access(folder.c_str(), W_OK | X_OK) == 0,
           "cannot write in '" << folder.string() << "': " << std::strerror(errno));
  // access() says yes to root on file systems that refuse all the same: try.
  std::string probe = (folder / ".defocusmatte-probe-XXXXXX").string();
  DM_CHECK(mkdtemp(probe.data()) != nullptr,
           "cannot write in '" << folder.string() << "': " << std::strerror(errno));
  rmdir(probe.c_str());
}

void CheckInputs(const fs::path& dest, const std::vector<std::string>& inputs, bool folder) {
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    std::error_code error;
    const fs::path resolved = fs::weakly_canonical(fs::absolute(input), error);
    if (error) continue;
    if (folder) {
      DM_CHECK(!IsWithin(resolved, dest), "the output folder '" << dest.string() << "' holds the input '"
                                              << input << "'; choose another folder");
    } else {
      DM_CHECK(resolved != dest, "the output '" << dest.string() << "' is the input '" << input
                                                 << "'; choose another name");
    }
  }
}

// Removes what `manifest` lists under `folder`, then the folders it leaves
// empty, then `folder` itself if nothing else is left.
void RemoveOwned(const fs::path& folder, const Manifest& manifest) {
  std::error_code error;
  std::vector<fs::path> folders;
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(folder, error); !error && it != fs::end(it);
       it.increment(error)) {
    const std::string relative = fs::relative(it->path(), folder).string();
    if (it->is_directory() && !it->is_symlink()) {
      folders.push_back(it->path());
      continue;
    }
    bool owned = relative == kManifestName;
    for (const std::string& pattern : manifest.patterns) owned = owned || Matches(pattern, relative);
    if (owned) files.push_back(it->path());
  }
  for (const fs::path& file : files) fs::remove(file, error);
  std::sort(folders.rbegin(), folders.rend());  // deepest first
  for (const fs::path& f : folders) fs::remove(f, error);  // only if empty
  fs::remove(folder, error);
}

void WriteManifest(const fs::path& folder, const OutputFolderOptions& options) {
  const fs::path temp = folder / (std::string(kManifestName) + ".tmp");
  {
    std::ofstream out(temp);
    out << "defocusmatte-output " << options.kind << "\n";
    for (const std::string& pattern : options.owned) out << pattern << "\n";
    DM_CHECK(out.good(), "cannot write '" << temp.string() << "'");
  }
  DM_CHECK(std::rename(temp.c_str(), (folder / kManifestName).c_str()) == 0,
           "cannot write '" << (folder / kManifestName).string() << "': " << std::strerror(errno));
}

void CheckOptions(const OutputFolderOptions& options) {
  DM_CHECK(!options.kind.empty() && options.kind.find_first_of("\n/ ") == std::string::npos,
           "output kind must be one word, got '" << options.kind << "'");
  for (const std::string& pattern : options.owned)
    DM_CHECK(!pattern.empty() && pattern.find('\n') == std::string::npos && pattern[0] != '/' &&
                 pattern.find("..") == std::string::npos,
             "bad output pattern '" << pattern << "'");
}

// The process umask, read without changing it (Linux >= 4.7); 022 if unknown.
unsigned ProcessUmask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("Umask:", 0) == 0) return static_cast<unsigned>(std::strtoul(line.c_str() + 6, nullptr, 8));
  return 022;
}

}  // namespace

unsigned DefaultFileMode() { return 0666u & ~ProcessUmask(); }

OutputState CheckOutputFolder(const std::string& path, const OutputFolderOptions& options) {
  CheckOptions(options);
  const fs::path dest = Resolve(path);
  std::error_code error;
  const fs::path cwd = fs::weakly_canonical(fs::current_path(error), error);
  DM_CHECK(error || !IsWithin(cwd, dest), "the output folder '" << dest.string()
                                             << "' is the working folder or holds it; name a new folder");
  CheckInputs(dest, options.inputs, true);
  const fs::file_status status = fs::symlink_status(dest, error);
  if (!fs::exists(status)) {
    CheckWritable(dest.parent_path(), dest);
    return OutputState::kAbsent;
  }
  DM_CHECK(fs::is_directory(status), "the output path '" << dest.string() << "' exists and is not a folder");
  CheckWritable(dest.parent_path(), dest);
  if (IsEmptyFolder(dest)) return OutputState::kEmpty;
  const Manifest manifest = ReadManifest(dest);
  DM_CHECK(manifest.present, "the output folder '" << dest.string()
               << "' exists and holds files defocusmatte did not write; choose a new folder");
  const std::string foreign = FirstForeignEntry(dest, manifest.patterns);
  DM_CHECK(foreign.empty(), "the output folder '" << dest.string() << "' holds '" << foreign
               << "', which defocusmatte did not write; choose a new folder");
  if (options.resume && manifest.kind == options.kind) return OutputState::kPrevious;
  DM_CHECK(options.overwrite, "the output folder '" << dest.string() << "' holds a previous " << manifest.kind
               << " output; pass --overwrite to replace it" << (options.kind == "video" &&
                   manifest.kind == "video" ? " or --resume to go on with it" : ""));
  DM_CHECK(access(dest.c_str(), W_OK | X_OK) == 0,
           "cannot replace '" << dest.string() << "': " << std::strerror(errno));
  return OutputState::kPrevious;
}

StagedOutputFolder::StagedOutputFolder(std::string dest, OutputFolderOptions options)
    : options_(std::move(options)) {
  options_.resume = false;
  CheckOutputFolder(dest, options_);
  const fs::path resolved = Resolve(dest);
  dest_ = resolved.string();
  std::string pattern = (resolved.parent_path() / ("." + resolved.filename().string() + ".staging-XXXXXX"))
                            .string();
  DM_CHECK(mkdtemp(pattern.data()) != nullptr,
           "cannot create a folder beside '" << dest_ << "': " << std::strerror(errno));
  staging_ = pattern;
  chmod(staging_.c_str(), 0777u & ~ProcessUmask());  // mkdtemp makes it 0700
}

StagedOutputFolder::~StagedOutputFolder() { Discard(); }

void StagedOutputFolder::Discard() {
  if (done_ || staging_.empty()) return;
  std::error_code error;
  fs::remove_all(staging_, error);
  done_ = true;
}

void StagedOutputFolder::Commit() {
  DM_CHECK(!done_, "the staged output for '" << dest_ << "' was already committed or discarded");
  WriteManifest(staging_, options_);
  const fs::path dest(dest_);
  const Manifest previous = ReadManifest(dest);
  const OutputState state = CheckOutputFolder(dest_, options_);
  if (state != OutputState::kPrevious) {
    DM_CHECK(std::rename(staging_.c_str(), dest_.c_str()) == 0,
             "cannot move the output into '" << dest_ << "': " << std::strerror(errno)
                 << " (it changed during the run)");
    done_ = true;
    return;
  }
  if (syscall(SYS_renameat2, AT_FDCWD, staging_.c_str(), AT_FDCWD, dest_.c_str(), RENAME_EXCHANGE) == 0) {
    done_ = true;  // staging_ now holds the previous output
    RemoveOwned(staging_, previous);
    return;
  }
  // No atomic exchange on this file system: move the previous output aside first.
  std::string aside = (dest.parent_path() / ("." + dest.filename().string() + ".old-XXXXXX")).string();
  DM_CHECK(mkdtemp(aside.data()) != nullptr, "cannot replace '" << dest_ << "': " << std::strerror(errno));
  fs::remove(aside);
  DM_CHECK(std::rename(dest_.c_str(), aside.c_str()) == 0,
           "cannot replace '" << dest_ << "': " << std::strerror(errno));
  if (std::rename(staging_.c_str(), dest_.c_str()) != 0) {
    const int saved = errno;
    std::rename(aside.c_str(), dest_.c_str());
    DM_CHECK(false, "cannot replace '" << dest_ << "': " << std::strerror(saved));
  }
  done_ = true;
  RemoveOwned(aside, previous);
}

std::string OpenOutputFolder(const std::string& path, const OutputFolderOptions& options) {
  OutputFolderOptions in_place = options;
  in_place.overwrite = false;
  const OutputState state = CheckOutputFolder(path, in_place);
  const fs::path dest = Resolve(path);
  if (state == OutputState::kAbsent) {
    std::error_code error;
    fs::create_directory(dest, error);  // mode 0777 & ~umask
    DM_CHECK(!error, "cannot create '" << dest.string() << "': " << error.message());
  }
  WriteManifest(dest, options);
  return dest.string();
}

void CheckOutputFile(const std::string& path, const std::vector<std::string>& inputs, bool overwrite) {
  const fs::path dest = Resolve(path);
  std::error_code error;
  const fs::file_status status = fs::status(dest, error);
  DM_CHECK(!fs::is_directory(status), "the output '" << dest.string() << "' is a folder; name a file");
  CheckInputs(dest, inputs, false);
  CheckWritable(dest.parent_path(), dest);
  DM_CHECK(!fs::exists(status) || overwrite,
           "the output file '" << dest.string() << "' exists; pass --overwrite to replace it");
}

}  // namespace dm
