// Scene files: defaults, overrides and errors that name the key.
#include "io/scene.h"
#include "io/scene_keys.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <set>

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
  // The shell's MPI layout: two values, replicated by default, distributed for MITC3 only.
  EXPECT_EQ(load_scene(write_scene(shell), {}).shell_layout, "replicated");
  EXPECT_EQ(load_scene(write_scene(shell + "shell_layout = \"distributed\"\n"), {}).shell_layout,
            "distributed");
  EXPECT_NE(error_of(shell + "shell_layout = \"sharded\"\n").find("'capsule.shell_layout'"),
            std::string::npos);
  EXPECT_NE(error_of(shell + "shell_tying = \"duran_liberman\"\nshell_layout = \"distributed\"\n")
                .find("built for capsule.shell_tying = \"mitc3\" only"),
            std::string::npos);
  EXPECT_NE(error_of("[capsule]\nshell_layout = \"distributed\"\n").find("applies to capsule.wall"),
            std::string::npos);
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
  // Issue 36 (fuzz.scene with UBSan, corpus_scene/ubsan_quote_after_invalid_value): a quote
  // inside an invalid value (`x = +e"...`) is no string for toml++, which tested the
  // U+01C0 after it as whitespace (unreachable code); such a quote opens no string here.
  EXPECT_NE(error_of("[capsule]\nmesh = +em\"a\xC7\x80" "b\"\n").find(":2: a non-ASCII"),
            std::string::npos);
  // Issue 37's session (fuzz.scene with UBSan, corpus_scene/ubsan_escaped_non_ascii): toml++
  // tests the character after a backslash in a multi-line string as whitespace, and the
  // first one after a line-ending backslash: non-ASCII there reached unreachable code.
  EXPECT_NE(error_of("[flow]\ntype = \"\"\"a\\\xC2\xA6" "b\"\"\"\n").find(":2: a backslash before a non-ASCII"),
            std::string::npos);
  EXPECT_NE(error_of("[flow]\ntype = \"\"\"a \\  \n  \xC2\xA6" "b\"\"\"\n").find("right after a line-ending backslash"),
            std::string::npos);
  EXPECT_NE(error_of("[flow]\ntype = \"a\\\xC2\xA6\"\n").find("a backslash before a non-ASCII"),
            std::string::npos);
  // A line-ending backslash followed by ASCII text, and non-ASCII text elsewhere, stay valid.
  EXPECT_EQ(error_of("[flow]\ntype = \"\"\"a \\\n  b\xC2\xA6\"\"\"\n").find("backslash"),
            std::string::npos);
  // Strings where TOML has them stay free: in arrays (also across lines), inline tables,
  // quoted and dotted quoted keys.
  for (const char* ok : {"[output]\ndir = [\"\xC3\xA9\", \"\xC3\xA9\"]\n",
                         "[output]\ndir = [\n  \"\xC3\xA9\",\n\"\xC3\xA9\"]\n",
                         "[output]\ndir = { a = \"\xC3\xA9\" }\n",
                         "[output]\n\"k\xC3\xA9\" = 1\n", "[output]\na.\"k\xC3\xA9\" = 1\n"})
    EXPECT_EQ(error_of(ok).find("non-ASCII"), std::string::npos) << ok;
}

// Issue 36, round four (fuzz.scene in CI, UBSan in toml++'s is_non_ascii_horizontal_whitespace):
// toml++ never sees a non-whitespace BMP code point; they are shifted to U+F0000 + c for the
// parse and shifted back. The text of strings and keys must come back exactly, from each of
// the three code-point ranges whose whitespace test ended in unreachable code
// (U+00E9, U+3002, U+FE50), from the ranges that had cases (U+1680 is whitespace, U+2026 is
// not), from outside the BMP (U+1F600), and with a whitespace character in a string (U+00A0).
TEST(Scene, NonAsciiTextComesBackExactly)
{
  const std::string text = "r\xC3\xA9s \xE3\x80\x82 \xEF\xB9\x90 \xE2\x80\xA6 \xE1\x9A\x80 "
                           "\xF0\x9F\x98\x80 \xC2\xA0 \xD0\x99";
  auto s = load_scene(write_scene("[output]\ndir = \"/tmp/" + text + "\" # " + text + "\n"));
  EXPECT_EQ(s.out_dir, "/tmp/" + text);
  s = load_scene(write_scene("[output]\ndir = '''/tmp/" + text + "\n" + text + "'''\n"));
  EXPECT_EQ(s.out_dir, "/tmp/" + text + "\n" + text);
  s = load_scene("", {"output.dir=\"/tmp/" + text + "\""});
  EXPECT_EQ(s.out_dir, "/tmp/" + text);
  // A quoted key comes back as written in the unknown-key message.
  const auto msg = error_of("[output]\n\"k" + text + "\" = 1\n");
  EXPECT_NE(msg.find("unknown key 'output.k" + text + "'"), std::string::npos) << msg;
  // The reserved plane-15 block (what the shift writes) is refused, literal or escaped.
  EXPECT_NE(error_of("[output]\ndir = \"a\xF3\xB0\x83\xA9\"\n")
                .find(":2: a character of the Supplementary Private Use"),
            std::string::npos);
  EXPECT_NE(error_of("[output]\ndir = \"a\\U000F00E9\"\n").find(":2: an escape \\U000F"),
            std::string::npos);
  // The input that passed the scan and reached toml++'s unreachable code (a quote after a
  // number's dot: `1."é"`, toml++ tests the é as a value terminator; seed
  // corpus_scene/ubsan_quote_after_number_dot, which fuzz.scene replays under UBSan): a
  // syntax error.
  EXPECT_NE(error_of("[capsule]\nmesh = 1.\"\xC3\xA9\"\n").find("TOML syntax error"),
            std::string::npos);
  // Malformed UTF-8 is still toml++'s to report, as a syntax error.
  EXPECT_NE(error_of("[output]\ndir = \"a\xC3(\"\n").find("TOML syntax error"), std::string::npos);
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

// Issue 19: the key table (io/scene_keys.h) is the one place a key is written; the
// reader, --help and the run identity come from it.
TEST(Scene, KeyTableGeneratesHelpAndIdentity)
{
  const std::string help = scene_keys_help();
  std::set<std::string> names;
  for (const auto& k : scene_keys())
  {
    EXPECT_TRUE(names.insert(k.name).second) << "twice in the table: " << k.name;
    const auto at = help.find("\n  " + k.name);
    const char after = at == std::string::npos ? '?' : help[at + 3 + k.name.size()];
    EXPECT_TRUE(after == ' ' || after == '\n') << k.name << " not in --help";
    EXPECT_FALSE(k.help.empty()) << k.name;
  }
  // Every identity entry is a key of the table (or what one key derives: goal.at ->
  // goal.until_steady), so no setting can change the numbers unseen by a resume.
  for (const auto& [k, v] : scene_settings(load_scene("", {"capsule.law_parameters={ C = 2.0 }",
                                                          "capsule.law=\"skalak\""})))
    EXPECT_TRUE(names.count(k) || k == "goal.until_steady" || k.rfind("capsule.law_parameters.", 0) == 0)
        << k;
}

// The default --help shows for a key is the default the reader uses: giving a key its
// shown default changes no setting (checked for every key with a single shown value).
TEST(Scene, ShownDefaultsAreTheReadersDefaults)
{
  const std::map<std::string, std::vector<std::string>> context{
      {"capsule.spontaneous_curvature", {"capsule.bending_modulus=0.01"}},
      {"capsule.shell_tying", {"capsule.wall=\"shell\"", "capsule.thickness=0.01"}},
      {"capsule.shell_newton_rtol", {"capsule.wall=\"shell\"", "capsule.thickness=0.01"}},
      {"capsule.shell_layout", {"capsule.wall=\"shell\"", "capsule.thickness=0.01"}},
      {"time.tolerance", {"time.scheme=\"rkc\""}},
      {"time.preconditioner", {"time.scheme=\"ros2\""}},
      {"time.jacobian_fluid", {"time.scheme=\"ros2\""}},
      {"time.jacobian_refresh", {"time.scheme=\"ros2\""}},
      {"goal.quantity", {"goal.tolerance=0.01"}},
      {"goal.tolerance", {"goal.quantity=\"D12\""}},
      {"goal.plan", {"goal.quantity=\"D12\""}},
      {"goal.safety", {"goal.quantity=\"D12\""}}};
  int checked = 0;
  for (const auto& k : scene_keys())
  {
    const std::string d = key_default(k);
    if (d.empty() || d.find_first_of(";/") != std::string::npos)
      continue;
    std::vector<std::string> base;
    if (auto it = context.find(k.name); it != context.end())
      base = it->second;
    std::vector<std::string> with = base;
    with.push_back(k.name + "=" + (k.type == "string" ? "\"" + d + "\"" : d));
    EXPECT_EQ(scene_settings(load_scene("", with)), scene_settings(load_scene("", base)))
        << k.name << " = " << d;
    EXPECT_EQ(load_scene("", with).out_dir, load_scene("", base).out_dir) << k.name;
    EXPECT_EQ(load_scene("", with).checkpoint_minutes, load_scene("", base).checkpoint_minutes)
        << k.name;
    ++checked;
  }
  EXPECT_GE(checked, 25);
}

// The planner's scenes are built in memory from the parsed file (with_values): the file
// is not read again, and the element-dependent defaults follow the new element.
TEST(Scene, WithValuesReadsTheSceneAgainInMemory)
{
  const std::string p = write_scene("[capsule]\nmesh = \"icosphere:320\"\n[flow]\nCa_s = 0.3\n");
  const Scene s = load_scene(p, {"time.t_end=2"});
  std::filesystem::remove(p); // with_values must not need the file
  const Scene t = with_values(s, {{"capsule.element", std::string("p2")}, {"time.t_end", 3.0},
                                  {"output.fields", false}});
  EXPECT_EQ(t.element, "p2");
  EXPECT_EQ(t.far_rule, "dunavant6");
  EXPECT_DOUBLE_EQ(t.near_factor, 1.5);
  EXPECT_DOUBLE_EQ(t.t_end, 3.0);
  EXPECT_DOUBLE_EQ(t.Ca_s, 0.3);
  EXPECT_FALSE(t.fields);
  EXPECT_EQ(t.mesh, "icosphere:320");
  EXPECT_EQ(t.overrides, (std::vector<std::string>{"time.t_end=2", "capsule.element='p2'",
                                                   "time.t_end=3", "output.fields=false"}));
  // The record of the overrides reads back to the same scene (what a resume does).
  const std::string q = write_scene("[capsule]\nmesh = \"icosphere:320\"\n[flow]\nCa_s = 0.3\n");
  EXPECT_EQ(scene_settings(load_scene(q, t.overrides)), scene_settings(t));
  EXPECT_THROW(with_values(s, {{"capsule.element", std::string("p3")}}), SceneError);
}
