#include "io/directory_lock.h"

#include "io/fault_hooks.h"
#include "io/output.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace capsule::io
{
namespace
{
/// Fault injection for the lock-race test (tests/cli_checks.py, lock_race): seconds to
/// wait between opening DIR/.lock and locking it, the window in which a second run
/// races (io/fault_hooks.h: the marker says the run is waiting, the release file ends
/// the wait). Changes no result.
void test_delay()
{
  if (const char* s = std::getenv("CAPSULE_FAULT_LOCK_DELAY_SECONDS"))
  {
    const double d = std::atof(s);
    if (d > 0 && d < 600)
      fault::wait(d);
  }
}
} // namespace

DirectoryLock::DirectoryLock(const std::string& dir)
    : _path((std::filesystem::path(dir) / ".lock").string())
{
  for (int attempt = 0; attempt < 100; ++attempt)
  {
    const int fd = ::open(_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd < 0)
      throw std::runtime_error("cannot create the lock file '" + _path + "': "
                               + std::strerror(errno));
    test_delay();
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    {
      const int err = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (err == EWOULDBLOCK)
      {
        const long pid = n > 0 ? std::atol(buf) : 0;
        throw std::runtime_error(
            "another run" + (pid > 0 ? " (PID " + std::to_string(pid) + ")" : std::string())
            + " is writing into '" + dir + "' (it holds the lock " + _path
            + "); use another --out, or wait for it to finish");
      }
      throw std::runtime_error("cannot lock '" + _path + "': " + std::strerror(err));
    }
    // Locked: is DIR/.lock still the file we hold (not removed by a releasing holder)?
    struct stat a{}, b{};
    if (::fstat(fd, &a) != 0 || ::stat(_path.c_str(), &b) != 0 || a.st_ino != b.st_ino
        || a.st_dev != b.st_dev)
    {
      ::close(fd);
      continue;
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0
        || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    {
      const int err = errno;
      ::unlink(_path.c_str());
      ::close(fd);
      // A full disk: an output error (exit 4), as any failed write.
      throw OutputError("cannot write the lock file '" + _path + "': " + std::strerror(err));
    }
    _fd = fd;
    return;
  }
  throw std::runtime_error("cannot take the lock '" + _path + "' (it keeps being replaced)");
}

void DirectoryLock::release()
{
  if (_fd < 0)
    return;
  ::unlink(_path.c_str()); // while held: a waiting run then finds the path gone and retries
  ::close(_fd);
  _fd = -1;
}

DirectoryLock::~DirectoryLock() { release(); }

DirectoryLock::DirectoryLock(DirectoryLock&& o) noexcept : _path(std::move(o._path)), _fd(o._fd)
{
  o._fd = -1;
}

DirectoryLock& DirectoryLock::operator=(DirectoryLock&& o) noexcept
{
  if (this != &o)
  {
    release();
    _path = std::move(o._path);
    _fd = o._fd;
    o._fd = -1;
  }
  return *this;
}

} // namespace capsule::io
