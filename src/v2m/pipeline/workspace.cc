#include "v2m/pipeline/workspace.h"

#include "v2m/core/error.h"
#include "v2m/pipeline/manifest.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>

namespace v2m::pipeline {

namespace fs = std::filesystem;

namespace {
constexpr const char* kTemporarySuffix = ".v2m-tmp";
}

const std::vector<std::string>& WorkspaceFolders() {
  static const std::vector<std::string> folders = {"frames",     "sparse",  "depth", "denoised",
                                                   "tessellate", "surface", "model", "report"};
  return folders;
}

Workspace Workspace::Open(const fs::path& root) {
  std::error_code ec;
  const fs::file_status status = fs::status(root, ec);
  Workspace ws(root);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw IoError(root.string() + ": exists and is not a folder (expected a video2mesh workspace)");
  }
  const bool empty = !fs::exists(status) || fs::is_empty(root, ec);
  if (empty) {
    fs::create_directories(root, ec);
    if (ec) throw IoError(root.string() + ": cannot create the workspace folder: " + ec.message());
    ws.Lock();
    WriteManifest(ws.manifest_path(), Manifest{});
    return ws;
  }
  if (!fs::is_regular_file(ws.manifest_path())) {
    throw Error(root.string() +
                ": not a video2mesh workspace (a non-empty folder without manifest.json); "
                "choose a new or empty folder");
  }
  ReadManifest(ws.manifest_path());  // validates; FormatError naming the file
  ws.Lock();  // before touching temporaries: they may be another live run's
  ws.RemoveStaleTemporaries();
  return ws;
}

fs::path Workspace::folder(const std::string& name) const {
  const auto& names = WorkspaceFolders();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw InvalidArgument("'" + name + "' is not a workspace folder");
  }
  return root_ / name;
}

fs::path Workspace::temporary_folder(const std::string& name) const {
  std::string hidden = ".";  // built by append: GCC 12 warns falsely on "." + string
  hidden += folder(name).filename().string();
  hidden += kTemporarySuffix;
  return root_ / hidden;
}

void Workspace::Lock() {
  const fs::path path = root_ / ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(path.string() + ": cannot open the workspace lock: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char pid[32] = {};
    const ssize_t n = ::read(fd, pid, sizeof pid - 1);
    ::close(fd);
    if (error == EWOULDBLOCK)
      throw Error(root_.string() + ": another video2mesh process (pid " + (n > 0 ? std::string(pid, n) : "?") +
                  ") is using this workspace; wait for it or use another folder");
    throw IoError(path.string() + ": cannot lock the workspace: " + std::strerror(error));
  }
  const std::string text = std::to_string(::getpid());
  if (::ftruncate(fd, 0) != 0 || ::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
    // The pid is only for the message above; the lock itself is held.
  }
  lock_fd_ = std::shared_ptr<const int>(new int(fd), [](const int* p) {
    ::close(*p);
    delete p;
  });
}

void Workspace::RemoveStaleTemporaries() const {
  for (const std::string& name : WorkspaceFolders()) {
    std::error_code ec;
    fs::remove_all(temporary_folder(name), ec);
    if (ec) {
      throw IoError(temporary_folder(name).string() +
                    ": cannot remove a killed run's temporary folder: " + ec.message());
    }
  }
}

}  // namespace v2m::pipeline
