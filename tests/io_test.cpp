#include "supercav/io.hpp"

#include "supercav/scenario.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <unistd.h>

namespace {

using namespace supercav;
namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

class IoTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("supercav_io_test_" + std::to_string(::getpid()));
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::vector<std::string> entries(const fs::path& folder) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  void stage_run(const fs::path& target, const std::string& text, bool replace) {
    StagedFolder folder(target, run_folder_kind(), replace);
    folder.create("metrics.json").append(text);
    folder.commit();
  }
};

TEST_F(IoTest, InputFilesMustBeRegularAndSmall) {
  EXPECT_EQ(input_error_of([&] { read_input_file(dir); }), dir.string() + ": file: is a folder, not a TOML file");
  EXPECT_EQ(input_error_of([] { read_input_file("/dev/zero"); }), "/dev/zero: file: is not a regular file");
  EXPECT_EQ(input_error_of([&] { read_input_file(dir / "none.toml"); }),
            (dir / "none.toml").string() + ": file: cannot be opened for reading: No such file or directory");
  write(dir / "big.toml", std::string(max_input_bytes + 1, '#'));
  EXPECT_EQ(input_error_of([&] { read_input_file(dir / "big.toml"); }),
            (dir / "big.toml").string() + ": file: is larger than 1048576 bytes, the limit for an input file");
  write(dir / "ok.toml", std::string(max_input_bytes, '#'));
  EXPECT_EQ(read_input_file(dir / "ok.toml").size(), max_input_bytes);
}

TEST_F(IoTest, AFolderThatKeepsAScenarioOrSweepFileSuggestsIt) {
  stage_run(dir / "run", "{}", false);
  write(dir / "run" / "scenario.toml", "");
  EXPECT_EQ(input_error_of([&] { read_input_file(dir / "run"); }),
            (dir / "run").string() + ": file: is a folder, not a TOML file; it keeps " +
                (dir / "run" / "scenario.toml").string() + ", the scenario of its run");
  fs::create_directory(dir / "sweep");
  write(dir / "sweep" / "sweep.toml", "");
  EXPECT_EQ(input_error_of([&] { read_input_file(dir / "sweep"); }),
            (dir / "sweep").string() + ": file: is a folder, not a TOML file; it keeps " +
                (dir / "sweep" / "sweep.toml").string() + ", its sweep, resolved");
}

TEST_F(IoTest, WriteErrorsCarryTheSystemsReason) {
  DiskFile full("/dev/full", 0);
  try {
    full.append("x");
    full.sync();
    FAIL() << "no error writing /dev/full";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/dev/full: write failed: No space left on device");
  }
  EXPECT_THROW(replace_file(dir / "no/such/folder/file.txt", "x"), std::runtime_error);
}

TEST_F(IoTest, ReplaceFileLeavesNoStagingBehind) {
  replace_file(dir / "a.txt", "one");
  replace_file(dir / "a.txt", "two");
  EXPECT_EQ(read_file(dir / "a.txt"), "two");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.txt"});
}

TEST_F(IoTest, AnythingButAnOutputFolderIsRefusedAndKept) {
  // mkdir d; echo x > d/thesis.tex: a folder of the user's, not a run folder.
  fs::create_directory(dir / "d");
  write(dir / "d/thesis.tex", "x\n");
  write(dir / "notes.txt", "notes\n");
  fs::create_symlink(dir / "d", dir / "link");
  const auto refusal = [&](const fs::path& target) {
    return input_error_of([&] { stage_run(target, "{}", true); });
  };
  EXPECT_EQ(refusal(dir / "d"), "--out: " + (dir / "d").string() +
                                    ": is not empty and is not a supercav output folder; choose another --out");
  EXPECT_EQ(refusal(dir / "notes.txt"),
            "--out: " + (dir / "notes.txt").string() +
                ": exists and is not a folder; supercav replaces only its own folders");
  EXPECT_EQ(refusal(dir / "link"), "--out: " + (dir / "link").string() +
                                       ": is a symbolic link; supercav writes only into folders it created");
  EXPECT_EQ(refusal("/dev/null"),
            "--out: /dev/null: exists and is not a folder; supercav replaces only its own folders");
  EXPECT_EQ(read_file(dir / "d/thesis.tex"), "x\n");
  // The other command's folder is named for what it is.
  fs::create_directory(dir / "sweep");
  write(dir / "sweep" / std::string(output_marker), std::string(sweep_folder_kind().marker_text));
  EXPECT_EQ(refusal(dir / "sweep"), "--out: " + (dir / "sweep").string() +
                                        ": is a supercav sweep folder (supercav sweep), not a supercav run folder "
                                        "(supercav simulate); choose another --out");
  EXPECT_EQ(read_file(dir / "notes.txt"), "notes\n");
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"d", "link", "notes.txt", "sweep"}));
  EXPECT_EQ(entries(dir / "sweep"), (std::vector<std::string>{std::string(output_marker)}));
}

TEST_F(IoTest, AnEarlierRunIsReplacedOnlyWhenAskedAndOnlyWhenItHoldsOnlyItsOwnFiles) {
  stage_run(dir / "run", "one", false);
  EXPECT_EQ(entries(dir / "run"), (std::vector<std::string>{".supercav", "metrics.json"}));
  EXPECT_EQ(input_error_of([&] { stage_run(dir / "run", "two", false); }),
            "--out: " + (dir / "run").string() +
                ": holds an earlier run; pass --force to replace it, or choose another --out");
  EXPECT_EQ(read_file(dir / "run/metrics.json"), "one");
  stage_run(dir / "run", "two", true);
  EXPECT_EQ(read_file(dir / "run/metrics.json"), "two");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"run"});

  write(dir / "run/thesis.tex", "x\n");
  EXPECT_EQ(input_error_of([&] { stage_run(dir / "run", "three", true); }),
            "--out: " + (dir / "run").string() +
                ": holds files that do not belong in it (thesis.tex); move them or choose another --out");
  EXPECT_EQ(read_file(dir / "run/thesis.tex"), "x\n");
}

TEST_F(IoTest, ASweepFolderIsNotARunFolder) {
  fs::create_directory(dir / "sweep");
  write(dir / "sweep" / std::string(output_marker), std::string(sweep_folder_kind().marker_text));
  EXPECT_EQ(check_output_folder(dir / "sweep", sweep_folder_kind()), OutputState::ours);
  EXPECT_THROW(check_output_folder(dir / "sweep", run_folder_kind()), InputError);
}

TEST_F(IoTest, AnEmptyFolderIsUsedAndAnUncommittedStagingFolderVanishes) {
  fs::create_directory(dir / "empty");
  EXPECT_EQ(check_output_folder(dir / "empty", run_folder_kind()), OutputState::empty);
  stage_run(dir / "empty", "one", false);
  EXPECT_EQ(read_file(dir / "empty/metrics.json"), "one");
  {
    StagedFolder abandoned(dir / "other", run_folder_kind(), false);
    abandoned.create("metrics.json").commit("never");
  }
  EXPECT_EQ(entries(dir), std::vector<std::string>{"empty"});
}

TEST_F(IoTest, OutputPathsMustNameAFolder) {
  for (const char* bad : {"", ".", "..", "./", "a/.."}) {
    EXPECT_THROW(output_path(bad), InputError) << bad;
  }
  EXPECT_EQ(output_path("runs/x/"), fs::path("runs/x"));
}

TEST_F(IoTest, ASecondLockNamesTheHolder) {
  const FolderLock held(dir);
  EXPECT_EQ(input_error_of([&] { FolderLock second(dir); }),
            fmt::format("--out: {}: is in use by process {}; wait for it to finish or choose another --out",
                        dir.string(), ::getpid()));
}

TEST_F(IoTest, ALockIsReleasedWithItsObject) {
  { const FolderLock first(dir); }
  EXPECT_NO_THROW(FolderLock second(dir));
}

}  // namespace
