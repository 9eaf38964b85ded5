#include "io/output.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace capsule::io
{
namespace
{
/// write(2) all of @p text to @p fd; false (errno set) on failure.
bool write_all(int fd, const std::string& text)
{
  std::size_t done = 0;
  while (done < text.size())
  {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
    {
      if (n == 0)
        errno = EIO;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string reason() { return std::strerror(errno); }
} // namespace

HistoryWriter::HistoryWriter(const std::string& path, const std::vector<std::string>& extra_columns)
    : _path(path), _extra(extra_columns.size())
{
  _fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  if (_fd < 0)
    throw OutputError("cannot write '" + path + "': " + reason());
  std::string header = "t,D12,theta_over_pi,L1,L2,L3,volume,area";
  for (const auto& c : extra_columns)
    header += "," + c;
  append(header + "\n");
}

HistoryWriter::HistoryWriter(const std::string& path, long long size,
                             const std::vector<std::string>& extra_columns)
    : _path(path), _extra(extra_columns.size())
{
  _fd = ::open(path.c_str(), O_WRONLY);
  if (_fd < 0)
    throw OutputError("cannot reopen '" + path + "' to resume: " + reason());
  const off_t end = ::lseek(_fd, 0, SEEK_END);
  if (end < size)
  {
    ::close(_fd);
    _fd = -1;
    throw OutputError("'" + path + "' has " + std::to_string(end) + " bytes, fewer than the "
                      + std::to_string(size) + " of the checkpoint: it was changed after "
                      "the checkpoint; cannot resume");
  }
  if (::ftruncate(_fd, size) != 0 || ::lseek(_fd, size, SEEK_SET) != size)
    throw OutputError("cannot cut '" + path + "' to the checkpoint: " + reason());
  _size = size;
}

void HistoryWriter::sync()
{
  if (_fd >= 0 && ::fsync(_fd) != 0)
    throw OutputError("cannot write '" + _path + "': " + reason());
}

HistoryWriter::~HistoryWriter()
{
  if (_fd >= 0)
    ::close(_fd);
}

void HistoryWriter::append(const std::string& text)
{
  if (!write_all(_fd, text))
  {
    const std::string why = reason();
    // Keep the file ending with a complete row.
    if (::ftruncate(_fd, _size) == 0)
      ::lseek(_fd, _size, SEEK_SET);
    throw OutputError("cannot write '" + _path + "': " + why);
  }
  _size += static_cast<long long>(text.size());
}

void HistoryWriter::write(double t, const geometry::ShapeMeasures& s, std::span<const double> extra)
{
  if (extra.size() != _extra)
    throw std::invalid_argument("HistoryWriter: " + std::to_string(extra.size()) + " extra values for "
                                + std::to_string(_extra) + " extra columns");
  std::ostringstream f;
  f.precision(12);
  f << t << ',' << s.D12 << ',' << s.theta / M_PI << ',' << s.L1 << ',' << s.L2 << ','
    << s.L3 << ',' << s.volume << ',' << s.area;
  for (double v : extra)
    f << ',' << v;
  f << '\n';
  append(f.str());
}

void write_file_atomically(const std::string& path, const std::string& text)
{
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  if (fd < 0)
    throw OutputError("cannot write '" + tmp + "': " + reason());
  if (!write_all(fd, text) || ::fsync(fd) != 0)
  {
    const std::string why = reason();
    ::close(fd);
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path + "': " + why + " (the previous file, if any, "
                      "is kept)");
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const std::string why = reason();
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path + "': " + why);
  }
}

void write_json_atomically(const std::string& path, const nlohmann::json& j)
{
  write_file_atomically(path, j.dump(2) + "\n");
}

} // namespace capsule::io
