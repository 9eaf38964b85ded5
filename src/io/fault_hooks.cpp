#include "io/fault_hooks.h"

#include <cstdlib>
#include <fcntl.h>
#include <unistd.h>

namespace capsule::io::fault
{

void wait(double seconds, const std::function<bool()>& stop)
{
  if (const char* m = std::getenv("CAPSULE_FAULT_MARKER"))
  {
    const int fd = ::open(m, O_CREAT | O_WRONLY | O_CLOEXEC, 0644);
    if (fd >= 0)
      ::close(fd);
  }
  const char* release = std::getenv("CAPSULE_FAULT_RELEASE_FILE");
  for (long i = 0; i < static_cast<long>(seconds * 100); ++i)
  {
    if ((stop && stop()) || (release && ::access(release, F_OK) == 0))
      return;
    ::usleep(10000);
  }
}

long env_step(const char* name)
{
  const char* v = std::getenv(name);
  if (!v || !*v)
    return -1;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return *end == '\0' && n >= 0 ? n : -1;
}

} // namespace capsule::io::fault
