// Scene files: defaults, overrides and errors that name the key.
#include "io/scene.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

using namespace capsule::io;

namespace
{
std::string write_scene(const std::string& text)
{
  auto p = std::filesystem::temp_directory_path() / "capsule_test_scene.toml";
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& text, std::vector<std::string> sets = {})
{
  try
  {
    load_scene(write_scene(text), sets);
  }
  catch (const SceneError& e)
  {
    return e.what();
  }
  return "";
}
} // namespace

TEST(Scene, ReadsKeysAndOverrides)
{
  auto s = load_scene(write_scene("[capsule]\nmesh = \"octasphere:512\"\nlaw = \"skalak\"\n"
                                  "law_parameters = { C = 2.0 }\n[flow]\nCa_s = 0.2\n"),
                      {"time.dt=0.001", "output.dir=elsewhere"});
  EXPECT_EQ(s.mesh, "octasphere:512");
  EXPECT_EQ(s.law, "skalak");
  EXPECT_DOUBLE_EQ(s.law_parameters.at("C"), 2.0);
  EXPECT_DOUBLE_EQ(s.Ca_s, 0.2);
  ASSERT_TRUE(s.dt.has_value());
  EXPECT_DOUBLE_EQ(*s.dt, 0.001);
  EXPECT_EQ(s.out_dir, "elsewhere");
}

TEST(Scene, UnknownKeyIsNamed)
{
  auto msg = error_of("[flow]\nCa = 0.6\n");
  EXPECT_NE(msg.find("unknown key 'flow.Ca'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("capsule_test_scene.toml"), std::string::npos) << msg;
  msg = error_of("[capsule]\n", {"capsule.mesh_size=3"});
  EXPECT_NE(msg.find("capsule.mesh_size"), std::string::npos) << msg;
}

TEST(Scene, OutOfRangeAndWrongTypeAreNamed)
{
  EXPECT_NE(error_of("[flow]\nCa_s = -1\n").find("'flow.Ca_s'"), std::string::npos);
  EXPECT_NE(error_of("[time]\nt_end = 1\ndt = 2\n").find("'time.dt'"), std::string::npos);
  EXPECT_NE(error_of("[capsule]\nradius = \"big\"\n").find("'capsule.radius' must be a number"),
            std::string::npos);
  EXPECT_NE(error_of("[time]\nscheme = \"rk9\"\n").find("time.scheme"), std::string::npos);
  // The shell's tying: two values, and only for the shell wall.
  const std::string shell = "[capsule]\nwall = \"shell\"\nthickness = 0.01\n";
  EXPECT_NE(error_of(shell + "shell_tying = \"mitc6\"\n").find("'capsule.shell_tying'"),
            std::string::npos);
  EXPECT_NE(error_of("[capsule]\nshell_tying = \"mitc3\"\n").find("applies to capsule.wall"),
            std::string::npos);
  EXPECT_EQ(load_scene(write_scene(shell + "shell_tying = \"duran_liberman\"\n"), {}).shell_tying,
            "duran_liberman");
}

TEST(Scene, EmptyFilesDirectoriesAndDeepKeysAreRefused)
{
  EXPECT_NE(error_of("").find("is empty"), std::string::npos);
  EXPECT_NE(error_of(" \n\t\n").find("is empty"), std::string::npos);
  std::string deep = "[flow]\n";
  for (int i = 0; i < 40; ++i)
    deep += "a.";
  EXPECT_NE(error_of(deep + "b = 1\n").find("nested deeper"), std::string::npos);
  try
  {
    load_scene(std::filesystem::temp_directory_path().string());
    ADD_FAILURE() << "a directory was accepted";
  }
  catch (const SceneError& e)
  {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_NE(error_of("[flow]\nCa_s = 0.6\n", {"time.t_end=1\nflow.Ca_s=2"}).find("line break"),
            std::string::npos);
}

TEST(Scene, FuzzFindings)
{
  // Found by tests/fuzz (libFuzzer + UBSan): a --set key of spaces only called back() on
  // an empty vector (capsule run segfaulted, exit 139).
  EXPECT_NE(error_of("[flow]\nCa_s = 0.6\n", {" =1"}).find("expected section.key=value"),
            std::string::npos);
  EXPECT_NE(error_of("[flow]\nCa_s = 0.6\n", {"   = x"}).find("expected section.key=value"),
            std::string::npos);  // A non-ASCII character outside strings reached undefined behaviour in toml++ 3.3
  // (U+0419 here); inside strings and comments non-ASCII text stays valid.
  EXPECT_NE(error_of("[flow]\ntype = \"linear\"\ngradient = [0, 1, \xD0\x99\n").find(":3: a non-ASCII"),
            std::string::npos);
  const std::string p = (std::filesystem::temp_directory_path() / "capsule_utf8.toml").string();
  {
    std::ofstream f(p);
    f << "\xEF\xBB\xBF# \xC3\xA9t\xC3\xA9 \"quoted\" 'x'\n[output]\ndir = \"r\xC3\xA9sultats\" # \xC3\xA9\n"
         "[capsule]\nlaw = '''h\xC3\xA9\nhooke'''\n[flow]\ntype = \"\"\"sh\\\"\xC3\xA9\"\"\"\n";
  }
  try
  {
    load_scene(p);
    ADD_FAILURE() << "expected the unknown law and flow to be refused";
  }
  catch (const SceneError& e)
  {
    // Parsed (non-ASCII only in strings and comments): the error is about the values.
    EXPECT_EQ(std::string(e.what()).find("non-ASCII"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_scene("", {"output.dir=/tmp/r\xC3\xA9sultats"}).out_dir, "/tmp/r\xC3\xA9sultats");
}


TEST(Scene, SyntaxErrorNamesFileAndLine)
{
  auto msg = error_of("[flow\nCa_s = 1\n");
  EXPECT_NE(msg.find("capsule_test_scene.toml:1"), std::string::npos) << msg;
}

// Issue 19: the shell's Newton tolerance changes the numbers, so it is a scene key (it
// was the environment variable CAPSULE_NEWTON_RTOL) and part of a checkpoint's identity
// (scene_settings), refused where it has no meaning.
TEST(Scene, ShellNewtonToleranceIsASceneKeyOfTheRunIdentity)
{
  const std::string shell = "[capsule]\nwall = \"shell\"\nthickness = 0.01\n";
  auto s = load_scene(write_scene(shell), {"capsule.shell_newton_rtol=1e-9"});
  EXPECT_DOUBLE_EQ(s.shell_newton_rtol, 1e-9);
  EXPECT_EQ(scene_settings(s).at("capsule.shell_newton_rtol"), "1e-09");
  auto d = load_scene(write_scene(shell));
  EXPECT_DOUBLE_EQ(d.shell_newton_rtol, 1e-5);
  EXPECT_NE(scene_settings(d).at("capsule.shell_newton_rtol"),
            scene_settings(s).at("capsule.shell_newton_rtol"));
  auto msg = error_of("[capsule]\n", {"capsule.shell_newton_rtol=1e-6"});
  EXPECT_NE(msg.find("'capsule.shell_newton_rtol' applies to capsule.wall = \"shell\" only"),
            std::string::npos) << msg;
  msg = error_of(shell, {"capsule.shell_newton_rtol=0"});
  EXPECT_NE(msg.find("capsule.shell_newton_rtol"), std::string::npos) << msg;
}
