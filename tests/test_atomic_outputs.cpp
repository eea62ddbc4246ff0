// Issue 19's atomic outputs: a plan or a simulation is written into a hidden folder beside
// --out and exchanged with it in one step, an earlier run's other outputs are dropped, and every
// write is checked after its flush and close (a full disk is exit code 2). Issue 27's outputs
// that fail loudly: standard output checked and flushed, SIGXFSZ ignored, and an --out that a
// run must not replace refused before anything is written.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

namespace fs = std::filesystem;

fs::path fresh_directory(const std::string& name) {
  const fs::path directory = fs::path(::testing::TempDir()) / name;
  fs::remove_all(directory);
  fs::create_directories(directory);
  return directory;
}

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> names_in(const fs::path& directory) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

//! Whether `directory` holds one whole plan: summary.json's sample count is setpoints.csv's rows
//! and the report ends. Returns the sample count, or -1.
int whole_plan_samples(const fs::path& directory) {
  const std::string csv = read(directory / "setpoints.csv");
  const std::string report = read(directory / "report.html");
  const auto summary = nlohmann::json::parse(read(directory / "summary.json"), nullptr, false);
  if (summary.is_discarded() || !summary.contains("samples")) return -1;
  const int rows = static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1;
  if (csv.empty() || csv.back() != '\n' || rows != summary["samples"].get<int>()) return -1;
  if (report.find("</html>") == std::string::npos) return -1;
  return rows;
}

TEST(AtomicOutputs, APlanReplacesAnEarlierSimulationAndKeepsTheUsersFiles) {
  const fs::path out = fresh_directory("exmo_atomic_replace") / "run";
  const std::string program = std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig3.yaml";
  ASSERT_EQ(
      exmo::testing::run_cli(fmt::format("simulate {} --out {}", program, out.string())).exit_code,
      0);
  std::ofstream(out / "notes.txt") << "mine";
  fs::create_directories(out / "figures");
  std::ofstream(out / "figures" / "a.svg") << "<svg/>";

  const auto plan = exmo::testing::run_cli(fmt::format("plan {} --out {}", program, out.string()));
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  // The simulation's tracking.csv and metrics.json are gone; what the user put there stays.
  EXPECT_EQ(names_in(out),
            (std::vector<std::string>{".exmo-output", "figures", "notes.txt", "report.html",
                                      "setpoints.csv", "summary.json"}));
  EXPECT_EQ(read(out / "notes.txt"), "mine");
  EXPECT_EQ(read(out / "figures" / "a.svg"), "<svg/>");
  EXPECT_GT(whole_plan_samples(out), 0);
  // No hidden folder is left beside it.
  EXPECT_EQ(names_in(out.parent_path()), std::vector<std::string>{"run"});
}

TEST(AtomicOutputs, AFailedWriteLeavesTheEarlierFolderAsItWas) {
  const fs::path out = fresh_directory("exmo_atomic_failed") / "run";
  {
    exmo::OutputFolder folder(out);
    folder.write("summary.json", [](std::ostream& o) { o << "old"; });
    folder.commit();
  }
  EXPECT_THROW(
      {
        exmo::OutputFolder folder(out);
        folder.write("summary.json", [](std::ostream& o) { o << "new"; });
        folder.write("setpoints.csv", [](std::ostream& o) {
          o << "half";
          o.setstate(std::ios::badbit);  // as a failing disk leaves the stream
        });
        folder.commit();
      },
      std::runtime_error);
  EXPECT_EQ(read(out / "summary.json"), "old");
  EXPECT_EQ(names_in(out.parent_path()), std::vector<std::string>{"run"});
}

TEST(AtomicOutputs, AFullDiskIsAnErrorNamingTheFile) {
  // /dev/full takes the open and fails every write, so only the check after the flush sees it.
  try {
    exmo::write_file_atomically("/dev/full", [](std::ostream& out) { out << "machine: x\n"; });
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), "cannot write /dev/full: No space left on device");
  }
  const auto urdf = exmo::testing::run_cli(fmt::format(
      "machine import-urdf {}/examples/urdf/excavator.urdf --out /dev/full", EXMO_SOURCE_DIR));
  EXPECT_EQ(urdf.exit_code, 2) << urdf.err;
  EXPECT_EQ(urdf.err, "exmo: --out: cannot write /dev/full: No space left on device\n");
}

TEST(AtomicOutputs, AFileSizeLimitMidPlanIsExitCode2AndKeepsTheOldPlan) {
  // A disk that fills while setpoints.csv is written: the shell's file-size limit (in 512-byte
  // blocks under sh). exmo ignores SIGXFSZ itself, so the write fails with EFBIG.
  const fs::path directory = fresh_directory("exmo_atomic_full");
  const fs::path out = directory / "run";
  const std::string small = std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig3.yaml";
  const std::string large = std::string(EXMO_SOURCE_DIR) + "/examples/ptp1-fig1.yaml";
  ASSERT_EQ(exmo::testing::run_cli(fmt::format("plan {} --out {}", small, out.string())).exit_code,
            0);
  const int old_samples = whole_plan_samples(out);
  ASSERT_GT(old_samples, 0);
  const std::string command =
      fmt::format("ulimit -f 200; exec {} plan {} --out {} 2>{}", EXMO_CLI_PATH, large,
                  out.string(), (directory / "err.txt").string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = read(directory / "err.txt");
  EXPECT_NE(err.find("--out " + out.string() + ": cannot write " + out.string() +
                     "/setpoints.csv: File too large"),
            std::string::npos)
      << err;
  EXPECT_EQ(whole_plan_samples(out), old_samples);
  EXPECT_EQ(names_in(directory), (std::vector<std::string>{"err.txt", "run"}));
}

TEST(AtomicOutputs, AKillMidWriteLeavesTheOldPlanOrTheNewOneWhole) {
  const fs::path directory = fresh_directory("exmo_atomic_kill");
  const fs::path out = directory / "run";
  const std::string small = std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig3.yaml";
  // 400 s at 10 ms: 40,001 rows, about 9 MB of setpoints.csv and a report to match.
  const fs::path large = directory / "long.yaml";
  std::ofstream(large) << "machine: exact\nmethod: ptp2\nspace: cylinders\npoints:\n"
                          "  - [1.089781, 1.194685, 1.052883]\n  - [1.089811, 1.371385, "
                          "1.084743]\ntiming: {mode: proportional, total_time: 400 s}\n";
  ASSERT_EQ(exmo::testing::run_cli(fmt::format("plan {} --out {}", small, out.string())).exit_code,
            0);
  const int old_samples = whole_plan_samples(out);
  ASSERT_GT(old_samples, 0);
  // How long a whole run takes here, so that the kills fall across it.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(exmo::testing::run_cli(
                fmt::format("plan {} --out {}", large.string(), (directory / "timed").string()))
                .exit_code,
            0);
  const double run_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove_all(directory / "timed");

  int saw_old = 0, saw_new = 0;
  for (int k = 1; k <= 8; ++k) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const std::string out_text = out.string(), large_text = large.string();
      execl(EXMO_CLI_PATH, EXMO_CLI_PATH, "plan", large_text.c_str(), "--out", out_text.c_str(),
            "--json", static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(run_time * k / 8.0));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    const int samples = whole_plan_samples(out);
    EXPECT_TRUE(samples == old_samples || samples == 40001) << "kill " << k << ": " << samples;
    if (samples == old_samples) ++saw_old;
    if (samples == 40001) ++saw_new;
    // Back to the old plan for the next kill (this run also clears what the killed one left).
    ASSERT_EQ(
        exmo::testing::run_cli(fmt::format("plan {} --out {}", small, out.string())).exit_code, 0);
    EXPECT_EQ(names_in(directory), (std::vector<std::string>{"long.yaml", "run"}));
  }
  // The first kills fall before any commit; the count of each is in the log.
  EXPECT_GT(saw_old, 0);
  std::printf("kills that left the old plan: %d, the new one: %d\n", saw_old, saw_new);
}

// Issue 27: outputs that fail loudly.

const std::string source{EXMO_SOURCE_DIR};
const std::string urdf = source + "/examples/urdf/excavator.urdf";
const std::string small_program = source + "/examples/ptp2-fig3.yaml";

//! Every path below `directory`, hidden ones too, relative and sorted.
std::vector<std::string> tree(const fs::path& directory) {
  std::vector<std::string> paths;
  for (const auto& entry : fs::recursive_directory_iterator(directory)) {
    paths.push_back(fs::relative(entry.path(), directory).string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

struct ShellRun {
  int exit_code{-1};
  std::string err;
};

//! `script` run by bash, with $EXMO the built exmo; stderr captured.
ShellRun bash(const std::string& script) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path base = fs::path(::testing::TempDir()) / fmt::format("exmo_loud_{}", test->name());
  std::ofstream(base.string() + ".sh") << script << "\n";
  const int status = std::system(
      fmt::format("EXMO={} bash {}.sh 2>{}.err", EXMO_CLI_PATH, base.string(), base.string())
          .c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(base.string() + ".err")};
}

TEST(LoudOutputs, StandardOutputOnAFullDiskIsExitCode2) {
  const std::string out = (fresh_directory("exmo_loud_full") / "plan").string();
  for (const std::string& command :
       {std::string("machine list"), std::string("machine show exact --json"),
        std::string("fk --machine exact --cylinders 1.2,1.2,1.2"), "machine import-urdf " + urdf,
        "plan " + small_program + " --out " + out + " --json", std::string("--help")}) {
    // Into a pipe every one of them writes and exits 0 …
    const auto piped = exmo::testing::run_cli(command);
    EXPECT_EQ(piped.exit_code, 0) << command << ": " << piped.err;
    EXPECT_FALSE(piped.out.empty()) << command;
    // … onto a full disk none of them claims success.
    const auto full = exmo::testing::run_cli(command + " >/dev/full");
    EXPECT_EQ(full.exit_code, 2) << command;
    EXPECT_EQ(full.err, "exmo: cannot write standard output: No space left on device\n") << command;
  }
  // A closed standard output is refused the same way.
  const auto closed = exmo::testing::run_cli("machine list >&-");
  EXPECT_EQ(closed.exit_code, 2);
  EXPECT_EQ(closed.err, "exmo: cannot write standard output: Bad file descriptor\n");
}

TEST(LoudOutputs, AFileSizeLimitIsExitCode2NamingTheFileNotADeathBySignal) {
  const fs::path directory = fresh_directory("exmo_loud_ulimit");
  // bash counts `ulimit -f` in KiB: the machine file, with its notes, is about 2 KiB.
  const auto printed = bash(fmt::format("ulimit -f 1; \"$EXMO\" machine import-urdf {} > {}", urdf,
                                        (directory / "printed.yaml").string()));
  EXPECT_EQ(printed.exit_code, 2);
  EXPECT_EQ(printed.err, "exmo: cannot write standard output: File too large\n");

  const fs::path run = directory / "run";
  const auto plan = bash(fmt::format(
      "ulimit -f 4; \"$EXMO\" plan {}/examples/ptp1-fig1.yaml --out {}", source, run.string()));
  EXPECT_EQ(plan.exit_code, 2);  // not 128 + SIGXFSZ
  EXPECT_EQ(plan.err,
            fmt::format("exmo: --out {0}: cannot write {0}/setpoints.csv: File too large\n",
                        run.string()));
  EXPECT_EQ(tree(directory), (std::vector<std::string>{"printed.yaml"}));
}

TEST(LoudOutputs, AnOutThatARunMustNotReplaceIsRefusedBeforeAnythingIsWritten) {
  const fs::path directory = fresh_directory("exmo_loud_refused");
  const fs::path work = directory / "work";
  fs::create_directories(work);
  std::ofstream(work / "notes.txt") << "mine";
  fs::create_directories(directory / "theirs" / "data");
  std::ofstream(directory / "theirs" / "notes.txt") << "theirs";
  const std::vector<std::string> before = tree(directory);
  const std::string advice =
      ": a run replaces its output folder whole; name a new or empty folder, or one exmo wrote "
      "(out/run, say)\n";
  const std::string here = fs::canonical(work).string();
  const std::vector<std::pair<std::string, std::string>> refusals{
      {".", "exmo: --out .: . is the working folder" + advice},
      {"./", "exmo: --out ./: ./ is the working folder" + advice},
      {"\"\"", "exmo: --out \"\": no folder named" + advice},
      {"..", "exmo: --out ..: .. holds the working folder, " + here + advice},
      {"/", "exmo: --out /: / holds the working folder, " + here + advice},
      {"../theirs",
       "exmo: --out ../theirs: ../theirs holds files exmo did not write (data/, "
       "notes.txt) and no .exmo-output" +
           advice}};
  for (const auto& [out, message] : refusals) {
    for (const std::string& command :
         {"plan " + small_program, "simulate " + small_program, std::string("teach --dig-cycle")}) {
      const auto refused =
          bash(fmt::format("cd {} && exec \"$EXMO\" {} --out {}", work.string(), command, out));
      EXPECT_EQ(refused.exit_code, 2) << command << " --out " << out;
      EXPECT_EQ(refused.err, message) << command;
    }
  }
  EXPECT_EQ(tree(directory), before);  // nothing written, no hidden folder left
  EXPECT_EQ(read(work / "notes.txt"), "mine");

  // The library refuses the same way, as an exmo::Error of kind value.
  try {
    exmo::OutputFolder folder(directory / "theirs");
    ADD_FAILURE() << "someone else's folder was taken";
  } catch (const exmo::Error& error) {
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Value);
    EXPECT_NE(std::string(error.what()).find("holds files exmo did not write"), std::string::npos);
  }
  EXPECT_EQ(tree(directory), before);
}

TEST(LoudOutputs, ANewAnEmptyOrAnExmoFolderIsWrittenWithItsMarker) {
  const fs::path directory = fresh_directory("exmo_loud_accepted");
  fs::create_directories(directory / "empty");
  // A folder an earlier exmo wrote, before the marker: only names exmo writes.
  fs::create_directories(directory / "earlier");
  std::ofstream(directory / "earlier" / "summary.json") << "{}";
  std::ofstream(directory / "earlier" / "recording.csv") << "t\n";
  for (const char* name : {"new/run", "empty", "earlier"}) {
    const fs::path out = directory / name;
    const auto plan =
        exmo::testing::run_cli(fmt::format("plan {} --out {}", small_program, out.string()));
    EXPECT_EQ(plan.exit_code, 0) << name << ": " << plan.err;
    EXPECT_EQ(read(out / ".exmo-output"),
              "exmo wrote this folder. A later exmo plan, simulate or teach into it replaces what "
              "exmo wrote and keeps the rest.\n")
        << name;
  }
  EXPECT_TRUE(fs::exists(directory / "earlier" / "recording.csv"));  // a teach-in's, kept
  // Once marked, the user's own files beside exmo's are no refusal: they are kept.
  std::ofstream(directory / "empty" / "notes.txt") << "mine";
  const auto again = exmo::testing::run_cli(
      fmt::format("simulate {} --out {}", small_program, (directory / "empty").string()));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read(directory / "empty" / "notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(directory / "empty" / "tracking.csv"));
}

}  // namespace
