#include "io/progress.h"

#include <cstdio>
#include <unistd.h>

namespace capsule::io
{

ProgressBar::ProgressBar(std::size_t total, bool enabled)
    : _total(total), _on(enabled && isatty(fileno(stderr))),
      _start(std::chrono::steady_clock::now()), _last(_start)
{
}

void ProgressBar::update(std::size_t done, const std::string& status)
{
  if (!_on)
    return;
  auto now = std::chrono::steady_clock::now();
  if (done != _total && now - _last < std::chrono::milliseconds(100))
    return;
  _last = now;
  double f = _total ? double(done) / _total : 1.0;
  double el = std::chrono::duration<double>(now - _start).count();
  double eta = f > 0 ? el * (1 - f) / f : 0;
  const int width = 30;
  int fill = static_cast<int>(f * width);
  std::string bar(fill, '#');
  bar += std::string(width - fill, '-');
  std::fprintf(stderr, "\r[%s] %3.0f%% %s  %.0fs left ", bar.c_str(), 100 * f,
               status.c_str(), eta);
  std::fflush(stderr);
}

void ProgressBar::finish()
{
  if (_on)
  {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
}

} // namespace capsule::io
