#include "io/replaced_files.h"

#include "io/output.h"

#include <filesystem>
#include <vector>

namespace capsule::io
{
namespace fs = std::filesystem;
namespace
{
/// The top-level files of a run (profiles/ and checkpoint/ apart).
constexpr const char* run_files[] = {"history.csv", "summary.json", "fields.xdmf", "fields.h5",
                                     "profile_xy.csv", "profile_yz.csv"};

bool is_profile(const fs::path& p)
{
  const std::string n = p.filename().string();
  return n.rfind("profile_", 0) == 0 && p.extension() == ".csv";
}

/// rename(2) @p from to @p to, replacing a file (or a whole folder) there.
void move_over(const fs::path& from, const fs::path& to)
{
  std::error_code ec;
  if (fs::is_directory(to, ec) && !fs::is_symlink(to, ec))
    fs::remove_all(to, ec);
  fs::rename(from, to, ec);
  if (ec)
    throw OutputError("cannot move '" + from.string() + "' to '" + to.string() + "': "
                      + ec.message());
}
} // namespace

void set_aside_earlier_run(const std::string& dir)
{
  const fs::path d(dir), aside = d / replaced_folder;
  std::error_code ec;
  std::vector<fs::path> files;
  for (const char* f : run_files)
    if (fs::exists(fs::symlink_status(d / f, ec)))
      files.push_back(f);
  std::vector<fs::path> profiles;
  if (fs::is_directory(d / "profiles", ec))
    for (const auto& e : fs::directory_iterator(d / "profiles", ec))
      if (is_profile(e.path()))
        profiles.push_back(fs::path("profiles") / e.path().filename());
  const bool checkpoint = fs::exists(fs::symlink_status(d / "checkpoint", ec));
  if (files.empty() && profiles.empty() && !checkpoint)
    return;
  fs::create_directory(aside, ec);
  if (ec)
    throw OutputError("cannot create '" + aside.string() + "' to set the earlier run's files "
                      "aside: " + ec.message() + "; nothing was changed in '" + dir + "'");
  if (!profiles.empty())
  {
    fs::create_directory(aside / "profiles", ec);
    if (ec)
      throw OutputError("cannot create '" + (aside / "profiles").string() + "': " + ec.message());
  }
  for (const auto& f : files)
    move_over(d / f, aside / f);
  for (const auto& f : profiles)
    move_over(d / f, aside / f);
  fs::remove(d / "profiles", ec); // only if now empty
  if (checkpoint)
    move_over(d / "checkpoint", aside / "checkpoint");
}

bool restore_earlier_run(const std::string& dir)
{
  const fs::path d(dir), aside = d / replaced_folder;
  std::error_code ec;
  if (!fs::is_directory(aside, ec))
    return false;
  // A failed or dead start's own files go first: none may sit beside the earlier run's.
  for (const char* f : run_files)
    fs::remove(d / f, ec);
  if (fs::is_directory(d / "profiles", ec))
    for (const auto& e : fs::directory_iterator(d / "profiles", ec))
      if (is_profile(e.path()))
        fs::remove(e.path(), ec);
  for (const auto& e : fs::directory_iterator(aside, ec))
  {
    const fs::path name = e.path().filename();
    if (name == "profiles")
    {
      fs::create_directories(d / "profiles", ec);
      for (const auto& p : fs::directory_iterator(e.path(), ec))
        move_over(p.path(), d / "profiles" / p.path().filename());
    }
    else
      move_over(e.path(), d / name);
  }
  fs::remove_all(aside, ec);
  return true;
}

void drop_earlier_run(const std::string& dir)
{
  std::error_code ec;
  fs::remove_all(fs::path(dir) / replaced_folder, ec);
}

} // namespace capsule::io
