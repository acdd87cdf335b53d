// The worker pool with real processes (/bin/sh, /bin/sleep): exit codes,
// signals, time limits, stderr, temporary files, and workers that die with
// their parent.

#include "roadschool/core/process.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

namespace roadschool {
namespace {

namespace fs = std::filesystem;

std::vector<TaskEnd> RunAll(WorkerPool& pool) {
  std::vector<TaskEnd> all;
  while (!pool.Done()) {
    for (TaskEnd& e : pool.Wait()) all.push_back(std::move(e));
  }
  return all;
}

Task Sh(int id, const std::string& script) { return Task{.id = id, .argv = {"/bin/sh", "-c", script}}; }

// gone, or a zombie nobody reaps (a container's init may not)
bool Dead(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const size_t paren = line.rfind(')');
  return paren == std::string::npos || line.substr(paren + 2, 1) == "Z";
}

bool DiesWithin(pid_t pid, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (Dead(pid)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return Dead(pid);
}

TEST(WorkerPool, ReportsExitCodesAndTheLastStderrLine) {
  WorkerPool pool({.max_jobs = 2, .forward_stderr = false});
  pool.Add(Task{.id = 1, .argv = {"/bin/true"}});
  pool.Add(Sh(2, "echo first >&2; echo 'the reason it failed' >&2; echo >&2; exit 3"));
  std::vector<TaskEnd> ends = RunAll(pool);
  ASSERT_EQ(ends.size(), 2u);
  std::sort(ends.begin(), ends.end(), [](const TaskEnd& a, const TaskEnd& b) { return a.id < b.id; });
  EXPECT_TRUE(ends[0].ok());
  EXPECT_EQ(ends[0].exit_code, 0);
  EXPECT_GT(ends[0].pid, 0);
  EXPECT_FALSE(ends[1].ok());
  EXPECT_EQ(ends[1].exit_code, 3);
  EXPECT_EQ(ends[1].signal, 0);
  EXPECT_FALSE(ends[1].timed_out);
  EXPECT_EQ(ends[1].stderr_tail, "the reason it failed");
  EXPECT_EQ(ends[1].Describe().rfind("exit code 3 after ", 0), 0u) << ends[1].Describe();
  EXPECT_NE(ends[1].Describe().find(": the reason it failed"), std::string::npos) << ends[1].Describe();
}

TEST(WorkerPool, NamesTheSignalThatEndedATask) {
  WorkerPool pool({.forward_stderr = false});
  pool.Add(Sh(7, "kill -SEGV $$"));
  const std::vector<TaskEnd> ends = RunAll(pool);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_EQ(ends[0].id, 7);
  EXPECT_EQ(ends[0].signal, SIGSEGV);
  EXPECT_EQ(ends[0].exit_code, -1);
  EXPECT_FALSE(ends[0].ok());
  EXPECT_NE(ends[0].Describe().find("killed by SIGSEGV"), std::string::npos) << ends[0].Describe();
}

TEST(WorkerPool, KillsAHungTaskAtItsLimit) {
  WorkerPool pool({.max_jobs = 2, .wall_limit_s = 0.3, .term_grace_s = 0.3});
  pool.Add(Task{.id = 1, .argv = {"/bin/sleep", "30"}});
  // one that ignores SIGTERM (an ignored signal stays ignored across exec): SIGKILL after the grace
  pool.Add(Sh(2, "trap '' TERM; exec /bin/sleep 30"));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TaskEnd> ends = RunAll(pool);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(ends.size(), 2u);
  std::sort(ends.begin(), ends.end(), [](const TaskEnd& a, const TaskEnd& b) { return a.id < b.id; });
  EXPECT_TRUE(ends[0].timed_out);
  EXPECT_EQ(ends[0].signal, SIGTERM);
  EXPECT_GE(ends[0].wall_s, 0.3);
  EXPECT_TRUE(ends[1].timed_out);
  EXPECT_EQ(ends[1].signal, SIGKILL);
  EXPECT_GE(ends[1].wall_s, 0.6);
  EXPECT_LT(took, 3.0);
  EXPECT_EQ(ends[0].Describe().rfind("killed at its wall-clock limit of 0.3 s (ran ", 0), 0u)
      << ends[0].Describe();
}

TEST(WorkerPool, RunsAtMostMaxJobsAtOnce) {
  WorkerPool pool({.max_jobs = 2});
  for (int i = 0; i < 5; ++i) pool.Add(Task{.id = i, .argv = {"/bin/sleep", "0.2"}});
  int most = 0, ended = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (!pool.Done()) {
    ended += static_cast<int>(pool.Poll().size());
    most = std::max(most, pool.running());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(ended, 5);
  EXPECT_EQ(most, 2);
  EXPECT_GE(took, 0.6);  // three rounds of 0.2 s
}

TEST(WorkerPool, ReportsAProgramThatCannotStart) {
  WorkerPool pool({});
  pool.Add(Task{.id = 4, .argv = {"/nonexistent/program"}});
  const std::vector<TaskEnd> ends = RunAll(pool);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_TRUE(ends[0].start_failed);
  EXPECT_FALSE(ends[0].ok());
  EXPECT_EQ(ends[0].Describe(), "could not start: /nonexistent/program: No such file or directory");
}

TEST(WorkerPool, SetsTheTaskEnvironment) {
  WorkerPool pool({});
  Task t = Sh(1, "test \"$ROADSCHOOL_POOL_TEST\" = yes && test -n \"$PATH\"");
  t.env = {"ROADSCHOOL_POOL_TEST=yes"};
  pool.Add(std::move(t));
  const std::vector<TaskEnd> ends = RunAll(pool);
  ASSERT_EQ(ends.size(), 1u);
  EXPECT_TRUE(ends[0].ok()) << ends[0].Describe();
}

TEST(WorkerPool, RemovesTheTemporaryFilesOfAFailedTask) {
  const fs::path dir = fs::temp_directory_path() / ("roadschool_pool_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string failed = (dir / "a.json").string(), fine = (dir / "b.json").string();
  const std::string video = (dir / ".v.tmp{pid}.mp4").string();
  WorkerPool pool({.max_jobs = 2});
  // the failed one leaves PATH.tmp.PID and a temporary of its own naming
  Task bad = Sh(1, "echo partial > '" + failed + ".tmp.'$$; echo frames > '" + dir.string() + "/.v.tmp'$$'.mp4'; exit 1");
  bad.outputs = {failed, video};
  Task good = Sh(2, "echo done > '" + fine + ".tmp.'$$; exit 0");
  good.outputs = {fine};
  pool.Add(std::move(bad));
  pool.Add(std::move(good));
  const std::vector<TaskEnd> ends = RunAll(pool);
  ASSERT_EQ(ends.size(), 2u);
  std::vector<std::string> left;
  for (const auto& f : fs::directory_iterator(dir)) left.push_back(f.path().filename().string());
  ASSERT_EQ(left.size(), 1u) << "the failed task's temporary files are removed";
  EXPECT_EQ(left[0].rfind("b.json.tmp.", 0), 0u) << "a task that ended well keeps its files";
  fs::remove_all(dir);
}

TEST(WorkerPool, DestroyingThePoolKillsItsTasks) {
  pid_t pid = -1;
  {
    WorkerPool pool({});
    pool.Add(Task{.id = 1, .argv = {"/bin/sleep", "30"}});
    pool.Poll();
    ASSERT_EQ(pool.pids().size(), 1u);
    pid = pool.pids()[0];
    EXPECT_FALSE(Dead(pid));
  }
  EXPECT_TRUE(Dead(pid));
}

// a parent process with a pool and a long task; the test kills the parent and looks for the task
void WorkersDieWithTheirParent(int sig, bool polls = true, int dies_of = 0) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    close(fds[0]);
    WorkerPool pool({.max_jobs = 2});
    pool.Add(Task{.id = 1, .argv = {"/bin/sleep", "30"}});
    pool.Add(Task{.id = 2, .argv = {"/bin/sh", "-c", "trap '' TERM INT; exec /bin/sleep 30"}});
    pool.Poll();
    const std::vector<pid_t> pids = pool.pids();
    [[maybe_unused]] const auto n = write(fds[1], pids.data(), pids.size() * sizeof(pid_t));
    close(fds[1]);
    for (;;) {
      if (polls) pool.Wait();  // as a real parent: polling its workers
      if (!polls) pause();     // a parent busy elsewhere
    }
  }
  close(fds[1]);
  pid_t workers[2] = {-1, -1};
  size_t got = 0;
  for (ssize_t n; got < sizeof workers && (n = read(fds[0], reinterpret_cast<char*>(workers) + got,
                                                      sizeof workers - got)) > 0;) {
    got += static_cast<size_t>(n);
  }
  close(fds[0]);
  if (got != sizeof workers) kill(parent, SIGKILL);  // never leave it behind
  ASSERT_EQ(got, sizeof workers);
  for (pid_t w : workers) ASSERT_FALSE(Dead(w));
  kill(parent, sig);
  int status = 0;
  waitpid(parent, &status, 0);
  const int expected = dies_of ? dies_of : sig;
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == expected) << "the parent dies of the signal";
  for (pid_t w : workers) EXPECT_TRUE(DiesWithin(w, 2.0)) << "worker " << w << " outlived its parent";
}

TEST(WorkerPool, WorkersDieWhenTheirParentIsKilled) { WorkersDieWithTheirParent(SIGKILL); }
TEST(WorkerPool, WorkersDieWhenTheirParentIsTerminated) { WorkersDieWithTheirParent(SIGTERM); }
TEST(WorkerPool, WorkersDieWhenTheirParentIsInterrupted) { WorkersDieWithTheirParent(SIGINT); }
// a parent that does not poll: its workers die at once, the parent 3 s later (SIGALRM)
TEST(WorkerPool, WorkersDieWhenTheirBusyParentIsTerminated) { WorkersDieWithTheirParent(SIGTERM, false, SIGALRM); }

TEST(DeferTermination, DeliversSIGTERMOnlyAfterTheScope) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    {
      DeferTermination defer;
      raise(SIGTERM);
      [[maybe_unused]] auto n = write(fds[1], "x", 1);  // still alive inside the scope
    }
    [[maybe_unused]] auto n = write(fds[1], "y", 1);  // never: SIGTERM ends it here
    _exit(0);
  }
  close(fds[1]);
  std::string got;
  char c;
  while (read(fds[0], &c, 1) == 1) got += c;
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_EQ(got, "x");
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
}

TEST(FileLock, OneHolderAtATimeAndTheFileGoesWithIt) {
  const fs::path dir = fs::temp_directory_path() / ("roadschool_lock_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "r.json.lock").string();
  {
    FileLock first(path);
    ASSERT_TRUE(first.held()) << first.why_not();
    FileLock second(path);
    EXPECT_FALSE(second.held());
    EXPECT_EQ(second.why_not(), "process " + std::to_string(getpid()) + " holds " + path);
    // another process is refused too
    const pid_t child = fork();
    if (child == 0) _exit(FileLock(path).held() ? 1 : 0);
    int status = 0;
    waitpid(child, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  EXPECT_FALSE(fs::exists(path));
  FileLock again(path);
  EXPECT_TRUE(again.held());
  FileLock nowhere((dir / "no" / "such" / "x.lock").string());
  EXPECT_FALSE(nowhere.held());
  EXPECT_NE(nowhere.why_not().find("cannot create"), std::string::npos) << nowhere.why_not();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roadschool
