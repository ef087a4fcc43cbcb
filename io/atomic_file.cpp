#include "laxray/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>

#include "laxray/base/error.hpp"

namespace laxray {

namespace {

// write every byte (short writes and signals are retried); false on an error
bool write_all(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::string parent_dir(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

}  // namespace

bool is_write_through(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

void sync_parent_dir(const std::string& path) {
  const std::string dir = parent_dir(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw Error(dir + ": cannot open the folder to sync " + path);
  // a file system that cannot sync folders (EINVAL) has nothing more to make durable
  const bool ok = ::fsync(fd) == 0 || errno == EINVAL;
  ::close(fd);
  if (!ok) throw Error(dir + ": cannot sync the folder after writing " + path);
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  // a FIFO, device or symlink (/dev/stdout) is written in place: a rename would replace it
  if (is_write_through(path)) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot write file");
    const bool ok = write_all(fd, bytes);
    if (::close(fd) != 0 || !ok) throw Error(path + ": write failed");
    return;
  }
  // a regular file: complete, synced temporary file, renamed over the target, folder synced
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw Error(path + ": cannot write file");
  const bool ok = write_all(fd, bytes) && ::fsync(fd) == 0;
  if (::close(fd) != 0 || !ok) {
    ::unlink(tmp.c_str());
    throw Error(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot move the finished file into place");
  }
  sync_parent_dir(path);
}

void ensure_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) throw Error(dir + ": cannot create output folder");
  if (::access(dir.c_str(), W_OK) != 0) throw Error(dir + ": output folder is not writable");
}

std::string recorded_path(const std::string& path) {
  const std::filesystem::path p(path);
  if (!p.is_absolute()) return path;
  std::error_code ec;
  const std::filesystem::path cwd = std::filesystem::current_path(ec);
  if (ec) return path;
  const std::filesystem::path rel = p.lexically_normal().lexically_relative(cwd);
  return rel.empty() ? path : rel.string();
}

}  // namespace laxray
