// Config files as a user writes them, through `lauv-hil config --check` / `run`: chains of
// `extends` (cycles, depth, each file read once), YAML aliases, a folder given as a file, and
// where a relative can.dbc is found.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string lauv_hil() { return binary_path("lauv-hil") + " "; }

// A fresh folder per test (ctest runs the tests of this binary in parallel processes).
std::string fresh_dir() { return lauv::test::fresh_test_dir("lauv-config-files-" + lauv::test::current_test_name()); }

using lauv::test::write_file;

int count_of(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

TEST(ConfigExtends, AFileExtendingItselfIsACycleNotACrash) {
  const std::string dir = fresh_dir();
  write_file(dir + "/self.yaml", "extends: self.yaml\n");
  const auto r = run_command(lauv_hil() + "config --check " + dir + "/self.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(fmt::format("config error: {0}/self.yaml:1: 'extends': a cycle of extends: {0}/self.yaml -> {0}/self.yaml",
                                   dir)),
            std::string::npos)
      << r.err;
}

TEST(ConfigExtends, TwoFilesExtendingEachOtherAreACycle) {
  const std::string dir = fresh_dir();
  write_file(dir + "/a.yaml", "# a\nextends: b.yaml\n");
  write_file(dir + "/b.yaml", "extends: ./a.yaml\n");  // another spelling of the same file
  for (const char* via : {"config --check", "trim --delta-s 0.01 --config", "sim --config", "run --fast --config"}) {
    const auto r = run_command(lauv_hil() + via + " " + dir + "/a.yaml");
    EXPECT_EQ(r.exit_code, 2) << via << "\n" << r.err;
    EXPECT_NE(r.err.find(fmt::format("{0}/b.yaml:1: 'extends': a cycle of extends: {0}/a.yaml -> {0}/b.yaml -> {0}/a.yaml", dir)),
              std::string::npos)
        << via << "\n" << r.err;
  }
}

TEST(ConfigExtends, ALongLegalChainIsReadOnceEachAndTooLongIsAnError) {
  const std::string dir = fresh_dir();
  fs::copy_file(source_path("config/lauv.yaml"), dir + "/level0.yaml");
  // 16 files in all: level15 -> level14 -> ... -> level0 (the complete config).
  for (int i = 1; i <= 15; ++i)
    write_file(fmt::format("{}/level{}.yaml", dir, i), fmt::format("extends: level{}.yaml\nsimulation:\n  seed: {}\n", i - 1, i));
  auto r = run_command(lauv_hil() + "config --check " + dir + "/level15.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 0; i <= 15; ++i) EXPECT_EQ(count_of(r.out, fmt::format("/level{}.yaml", i)), i == 15 ? 2 : 1) << r.out;
  EXPECT_NE(r.out.find(fmt::format("extends: {0}/level15.yaml -> {0}/level14.yaml -> ", dir)), std::string::npos) << r.out;
  // The top file's value wins.
  r = run_command(lauv_hil() + "sim --duration 0.01 --json --config " + dir + "/level15.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.err;

  write_file(dir + "/level16.yaml", "extends: level15.yaml\n");
  r = run_command(lauv_hil() + "config --check " + dir + "/level16.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'extends': more than 16 files in the chain of extends: " + dir + "/level16.yaml -> " + dir +
                       "/level15.yaml -> "),
            std::string::npos)
      << r.err;
}

TEST(ConfigExtends, AMissingOrFolderBaseNamesTheLine) {
  const std::string dir = fresh_dir();
  fs::create_directories(dir + "/sub");
  write_file(dir + "/top.yaml", "\nextends: sub\n");
  const auto r = run_command(lauv_hil() + "config --check " + dir + "/top.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/top.yaml:2: 'extends': not a file: " + dir + "/sub"), std::string::npos) << r.err;
}

TEST(ConfigFile, AFolderGivenAsConfigIsAClearError) {
  const std::string dir = fresh_dir();
  for (const char* command : {"config --check", "sim --config", "trim --delta-s 0 --config", "run --fast --config"}) {
    const auto r = run_command(lauv_hil() + command + " " + dir);
    EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
    EXPECT_EQ(r.err, fmt::format("config error: {}:0: is a folder, not a YAML file\n", dir)) << command;
  }
}

// yaml-cpp shares aliased nodes: a self-reference is a cycle, nested aliases expand
// exponentially. Both are refused at their line.
const char* const kAliasBomb =
    "a: &a [x, x, x, x, x, x, x, x, x]\n"
    "b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
    "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\n"
    "d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
    "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]\n"
    "f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
    "g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]\n"
    "h: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]\n"
    "i: &i [*h, *h, *h, *h, *h, *h, *h, *h, *h]\n";

TEST(ConfigFile, AliasesAreRefusedWithTheirLine) {
  const std::string dir = fresh_dir();
  write_file(dir + "/bomb.yaml", std::string("extends: ") + source_path("config/lauv.yaml") + "\n" + kAliasBomb);
  write_file(dir + "/self.yaml", "extends: " + source_path("config/lauv.yaml") + "\nvehicle: &v\n  name: *v\n");
  auto r = run_command(lauv_hil() + "config --check " + dir + "/bomb.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/bomb.yaml:3: a YAML alias (*name) is not accepted"), std::string::npos) << r.err;
  r = run_command(lauv_hil() + "run --fast --duration 1 --config " + dir + "/self.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/self.yaml:3: a YAML alias (*name) is not accepted"), std::string::npos) << r.err;
  // A scenario file too.
  write_file(dir + "/scenario.yaml", "faults:\n  - &f {kind: drop, target: {link: can}, params: {probability: 0.5}}\n  - *f\n");
  r = run_command(lauv_hil() + "run --fast --duration 1 --set devices_on=serial --set serial.tty_dir=" + dir +
                  "/tty --log-dir " + dir + "/run --control none --scenario " + dir + "/scenario.yaml --config " +
                  source_path("config/lauv.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/scenario.yaml:3: a YAML alias (*name) is not accepted"), std::string::npos) << r.err;
}

TEST(ConfigFile, DeepNestingOrAnEndlessFileIsAClearError) {
  const std::string dir = fresh_dir();
  write_file(dir + "/deep.yaml", "extends: " + source_path("config/lauv.yaml") + "\nvehicle: " + std::string(5000, '[') +
                                std::string(5000, ']') + "\n");
  auto r = run_command(lauv_hil() + "config --check " + dir + "/deep.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/deep.yaml:2: YAML nested too deeply"), std::string::npos) << r.err;
  r = run_command(lauv_hil() + "config --check /dev/zero");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err, "config error: /dev/zero:0: larger than 16 MiB: not a file lauv-hil reads\n");
  write_file(dir + "/zero.yaml", "extends: /dev/zero\n");
  r = run_command(lauv_hil() + "config --check " + dir + "/zero.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/zero.yaml:1: 'extends': not a file: /dev/zero"), std::string::npos) << r.err;
}

TEST(ConfigFile, AnUnknownKeyAddedByAnExtendingFileNamesItsLine) {
  const std::string dir = fresh_dir();
  write_file(dir + "/merge.yaml", "extends: " + source_path("config/lauv.yaml") + "\n\n<<: {a: 1}\n");
  const auto r = run_command(lauv_hil() + "config --check " + dir + "/merge.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/merge.yaml:3: '<<': unknown key"), std::string::npos) << r.err;
}

TEST(ConfigFile, AMappingUsedAsAKeyIsAnErrorNotAnAbort) {
  const std::string dir = fresh_dir();
  write_file(dir + "/key.yaml", "extends: " + source_path("config/lauv.yaml") + "\n? [a, b]\n: 1\n");
  const auto r = run_command(lauv_hil() + "config --check " + dir + "/key.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/key.yaml:2: a key must be a plain name"), std::string::npos) << r.err;
}

// A relative can.dbc is relative to the file that names it, wherever that file is; a config
// naming none gets the project's can-defs/lauv.dbc.
// Each run its own --log-dir RUN (a folder holding a run is refused).
std::string serial_run(const std::string& dir, const std::string& config, const std::string& run) {
  return fmt::format("{} run --fast --duration 0.5 --quiet --set devices_on=serial --set serial.tty_dir={}/tty "
                     "--log-dir {}/{} --control none --config {}",
                     binary_path("lauv-hil"), dir, dir, run, config);
}

TEST(ConfigDbcPath, ARelativeDbcIsFoundNextToTheFileThatNamesIt) {
  const std::string dir = fresh_dir();
  fs::create_directories(dir + "/bus");
  fs::create_directories(dir + "/mine");
  fs::copy_file(source_path("can-defs/lauv.dbc"), dir + "/bus/bench.dbc");
  write_file(dir + "/bus/base.yaml", "extends: " + source_path("config/lauv.yaml") + "\ncan:\n  dbc: bench.dbc\n");
  write_file(dir + "/mine/top.yaml", "extends: ../bus/base.yaml\n");
  auto r = run_command(serial_run(dir, dir + "/mine/top.yaml", "top"));
  EXPECT_EQ(r.exit_code, 0) << r.err;

  write_file(dir + "/mine/wrong.yaml", "extends: ../bus/base.yaml\ncan:\n  dbc: missing.dbc\n");
  r = run_command(serial_run(dir, dir + "/mine/wrong.yaml", "wrong"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(dir + "/mine/missing.dbc"), std::string::npos) << r.err;

  // Outside config/ and naming no DBC: the project's.
  fs::copy_file(source_path("config/lauv.yaml"), dir + "/mine/copy.yaml");
  r = run_command(serial_run(dir, dir + "/mine/copy.yaml", "copy"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace lauv::test
