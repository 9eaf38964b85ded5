// One run at a time per output directory: an flock(2) on DIR/.lock.
#pragma once

#include <string>

namespace capsule::io
{

/// The exclusive lock of an output directory, held for the lifetime of the object.
///
/// The lock is an flock(2) on DIR/.lock, which also holds the PID of its holder (for the
/// message a second run gets). The kernel releases an flock when its process dies, so a
/// lock file left by a killed run is free again and is taken over; no process ever
/// decides from a PID that a lock is stale, so a live lock cannot be stolen (the race of
/// issue 20: read a stale PID, the old holder's successor takes the lock, unlink it).
/// After flock succeeds the holder checks that DIR/.lock is still the file it locked
/// (another holder may have removed it while releasing) and retries if not.
class DirectoryLock
{
public:
  /// An unheld lock.
  DirectoryLock() = default;
  /// Take the lock of directory @p dir (which must exist). Throws std::runtime_error
  /// naming the holder's PID if another process holds it, or the system's reason;
  /// io::OutputError if the lock file cannot be written (full disk).
  explicit DirectoryLock(const std::string& dir);
  /// Releases the lock (removes DIR/.lock while still holding it).
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  DirectoryLock(DirectoryLock&& o) noexcept;
  DirectoryLock& operator=(DirectoryLock&& o) noexcept;

  /// True while held.
  bool held() const { return _fd >= 0; }
  /// Release now (idempotent).
  void release();

private:
  std::string _path;
  int _fd = -1;
};

} // namespace capsule::io
