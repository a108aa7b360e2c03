#include "store/blob_dir.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>

namespace rmx::store {
namespace {

std::string ErrnoText(const std::string& what, int err) { return what + ": " + std::strerror(err); }

// Closes a descriptor on scope exit.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

Status WriteAll(int fd, const uint8_t* p, size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return Status::Io(ErrnoText("write " + path, errno));
    }
    p += w;
    n -= size_t(w);
  }
  return Status::Ok();
}

Status SyncPath(const std::string& path, int flags) {
  Fd f{::open(path.c_str(), flags | O_CLOEXEC)};
  if (f.fd < 0) return Status::Io(ErrnoText("open " + path, errno));
  if (::fsync(f.fd) != 0) return Status::Io(ErrnoText("fsync " + path, errno));
  return Status::Ok();
}

}  // namespace

bool BlobDir::ValidName(const std::string& name) {
  if (name.size() != 64) return false;
  for (char c : name)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

Result<BlobDir> BlobDir::Open(std::string dir, uint64_t evict_min_bytes) {
  const bool created = ::mkdir(dir.c_str(), 0755) == 0;
  if (!created && errno != EEXIST) return Status::Io(ErrnoText("create " + dir, errno));
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return Status::Io(ErrnoText("stat " + dir, errno));
  if (!S_ISDIR(st.st_mode)) return Status::Io(dir + " exists and is not a directory");
  // A new directory's entry is durable only once its parent is: a durable Write() into it relies on it.
  if (created) {
    const size_t slash = dir.find_last_of('/');
    const std::string parent = slash == std::string::npos ? "." : slash == 0 ? "/" : dir.substr(0, slash);
    RMX_RETURN_IF_ERROR(SyncPath(parent, O_RDONLY | O_DIRECTORY));
  }
  return BlobDir(std::move(dir), evict_min_bytes);
}

void BlobDir::EvictPrevious(const std::string& path) const {
  if (!previous_.empty()) {
    // By now its writeback, started when it was written, has usually finished: DONTNEED drops the
    // clean pages and leaves the rest. A file removed since is simply not found.
    Fd f{::open(previous_.c_str(), O_RDONLY | O_CLOEXEC)};
    if (f.fd >= 0) (void)::posix_fadvise(f.fd, 0, 0, POSIX_FADV_DONTNEED);
  }
  previous_ = path;
}

Status BlobDir::Write(const std::string& name, const core::Bytes& data, bool sync) const {
  if (!ValidName(name)) return Status::InvalidArgument("blob name '" + name + "' is not a hex SHA-256");
  const std::string path = PathOf(name), tmp = path + ".tmp";
  const bool evict = evict_min_bytes_ > 0 && data.size() >= evict_min_bytes_;
  Status s;
  {
    Fd f{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
    if (f.fd < 0) return Status::Io(ErrnoText("create " + tmp, errno));
    s = WriteAll(f.fd, data.data(), data.size(), tmp);
    if (s.ok() && sync && ::fsync(f.fd) != 0) s = Status::Io(ErrnoText("fsync " + tmp, errno));
    if (s.ok() && evict) {
      // A synced file is clean: its pages can go now. Otherwise start its writeback, without waiting
      // for it, so that its pages are clean by the time the next Write() drops them.
      if (sync) (void)::posix_fadvise(f.fd, 0, 0, POSIX_FADV_DONTNEED);
      else (void)::sync_file_range(f.fd, 0, 0, SYNC_FILE_RANGE_WRITE);
    }
  }
  if (s.ok() && ::rename(tmp.c_str(), path.c_str()) != 0) s = Status::Io(ErrnoText("rename " + tmp, errno));
  if (!s.ok()) {
    ::unlink(tmp.c_str());
    return s;
  }
  if (evict) EvictPrevious(sync ? std::string() : path);
  // The rename is durable only once the directory is.
  if (sync) return SyncPath(dir_, O_RDONLY | O_DIRECTORY);
  return Status::Ok();
}

Result<core::Bytes> BlobDir::Read(const std::string& name, uint64_t size) const {
  if (!ValidName(name)) return Status::InvalidArgument("blob name '" + name + "' is not a hex SHA-256");
  const std::string path = PathOf(name);
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (f.fd < 0) {
    if (errno == ENOENT) return Status::NotFound("blob file " + path + " is missing");
    return Status::Io(ErrnoText("open " + path, errno));
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return Status::Io(ErrnoText("stat " + path, errno));
  if (uint64_t(st.st_size) != size)
    return Status::Corrupt("blob file " + path + " holds " + std::to_string(st.st_size) + " bytes, not " +
                           std::to_string(size));
  core::Bytes out(size);
  size_t done = 0;
  while (done < size) {
    const ssize_t r = ::read(f.fd, out.data() + done, size - done);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return Status::Io(ErrnoText("read " + path, errno));
    if (r == 0) return Status::Corrupt("blob file " + path + " ended after " + std::to_string(done) + " bytes");
    done += size_t(r);
  }
  return out;
}

bool BlobDir::Holds(const std::string& name, uint64_t size) const {
  if (!ValidName(name)) return false;
  struct stat st {};
  return ::stat(PathOf(name).c_str(), &st) == 0 && S_ISREG(st.st_mode) && uint64_t(st.st_size) == size;
}

Status BlobDir::Remove(const std::string& name) const {
  if (!ValidName(name)) return Status::InvalidArgument("blob name '" + name + "' is not a hex SHA-256");
  if (::unlink(PathOf(name).c_str()) != 0 && errno != ENOENT)
    return Status::Io(ErrnoText("remove " + PathOf(name), errno));
  return Status::Ok();
}

Status BlobDir::List(std::vector<std::string>* names, std::vector<std::string>* others) const {
  std::unique_ptr<DIR, int (*)(DIR*)> d(::opendir(dir_.c_str()), ::closedir);
  if (!d) return Status::Io(ErrnoText("list " + dir_, errno));
  errno = 0;
  while (const dirent* e = ::readdir(d.get())) {
    const std::string entry = e->d_name;
    if (entry == "." || entry == "..") continue;
    (ValidName(entry) ? names : others)->push_back(entry);
  }
  if (errno != 0) return Status::Io(ErrnoText("list " + dir_, errno));
  return Status::Ok();
}

Status BlobDir::RemoveOther(const std::string& entry) const {
  if (entry.empty() || entry.find('/') != std::string::npos || entry == "." || entry == "..")
    return Status::InvalidArgument("'" + entry + "' is not an entry of " + dir_);
  struct stat st {};
  const std::string path = PathOf(entry);
  if (::lstat(path.c_str(), &st) != 0) return errno == ENOENT ? Status::Ok() : Status::Io(ErrnoText("stat " + path, errno));
  if (!S_ISREG(st.st_mode)) return Status::InvalidArgument(path + " is not a plain file");
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) return Status::Io(ErrnoText("remove " + path, errno));
  return Status::Ok();
}

}  // namespace rmx::store
