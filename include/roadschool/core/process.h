#pragma once
// Child processes: the one worker pool of eval, collect, dagger and rollouts
// (libsumo holds one simulation per process, so parallel work is processes).
//
//   WorkerPool pool({.max_jobs = 2, .wall_limit_s = 60});
//   for (...) pool.Add({.id = i, .argv = {exe, "eval-worker", ...}, .outputs = {record_file}});
//   while (!pool.Done()) {
//     for (const TaskEnd& end : pool.Wait()) {
//       if (end.ok()) ... else record(end.Describe());
//     }
//   }
//
// Workers die with their parent: each child sets PR_SET_PDEATHSIG(SIGKILL)
// before exec and exits at once if its parent is already gone. While a pool
// lives, SIGTERM, SIGINT and SIGHUP kill the workers at once; the next
// Poll()/Wait() (or the pool's destructor) reaps them (removing their
// temporaries), removes the held FileLocks' files and lets the signal end the
// process (a second signal, or no poll within 3 s, ends it at once). The
// pool must live on the thread that made it (the death signal follows the
// forking thread), normally the main thread.

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <deque>
#include <string>
#include <vector>

namespace roadschool {

/// Starts `args[0]` with `args` (the current environment); returns its pid, or
/// -1 if it could not be started. A bare process: no time limit, and it
/// outlives its parent; workers belong in a WorkerPool.
pid_t SpawnProcess(const std::vector<std::string>& args);

/// Options of a WorkerPool.
struct WorkerPoolSettings {
  int max_jobs = 1;               // processes running at once (>= 1)
  double wall_limit_s = 0.0;      // a task's wall-clock limit, unless it sets its own; 0: none
  double term_grace_s = 1.0;      // past its limit a task gets SIGTERM, then SIGKILL this much later
  double poll_interval_s = 0.01;  // Wait() sleeps this long between polls
  bool forward_stderr = true;     // copy each task's stderr to ours, line by line (it is always read)
};

/// A process to run: argv[0] is the program's path (no PATH search).
struct Task {
  int id = 0;  // the caller's; reported back in TaskEnd
  std::vector<std::string> argv = {};
  std::vector<std::string> env = {};  // "NAME=VALUE" set on top of this process's environment
  double wall_limit_s = -1.0;         // < 0: the pool's; 0: none
  /// Files the task writes by temp + rename: when the task does not end well (non-zero exit,
  /// signal, time limit), the pool removes their temporaries: PATH.tmp.PID for an entry PATH (PID:
  /// the task's), or the entry itself with "{pid}" replaced by the PID when it holds "{pid}".
  std::vector<std::string> outputs = {};
  /// Its stdout goes where its stderr goes (read by the pool), not to ours: a tool's chatter.
  bool stdout_to_stderr = false;
};

/// How a task ended.
struct TaskEnd {
  int id = 0;                 // Task::id
  pid_t pid = -1;             // -1: never started
  int exit_code = -1;         // its exit code; -1 when a signal ended it
  int signal = 0;             // the signal that ended it; 0 when it exited
  bool timed_out = false;     // the pool killed it at its wall-clock limit
  bool start_failed = false;  // could not be started (fork or exec failed; see stderr_tail)
  double wall_s = 0.0;        // from start to end
  double wall_limit_s = 0.0;  // the limit it ran under (0: none)
  std::string stderr_tail;    // its last non-empty line on stderr (at most 400 characters)

  /// Exited with code 0.
  bool ok() const { return !start_failed && !timed_out && signal == 0 && exit_code == 0; }
  /// One line for a record or a progress line: "exit code 2 after 0.41 s: roadschool: bad.yaml: ...",
  /// "killed by SIGSEGV (Segmentation fault) after 3.20 s", "killed at its wall-clock limit of 2 s
  /// (ran 3.00 s)", "could not start: ...". For an ok() task, "exit code 0 after ...".
  std::string Describe() const;
};

/// Runs tasks as child processes, at most `max_jobs` at once, without blocking:
/// starts queued tasks while there is room, reaps the ended, kills those past
/// their limit. Destroying the pool kills what still runs (SIGKILL).
class WorkerPool {
 public:
  explicit WorkerPool(const WorkerPoolSettings& settings);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues a task; it starts in the next Poll() or Wait() that has room.
  void Add(Task task);
  /// Starts what fits, kills what is past its limit, returns the tasks that ended since the last
  /// call (in the order they were seen ending). Never blocks.
  std::vector<TaskEnd> Poll();
  /// Polls until at least one task ends (returns those), or until nothing is queued or running
  /// (returns none).
  std::vector<TaskEnd> Wait();
  /// Nothing queued and nothing running.
  bool Done() const { return queue_.empty() && running_.empty(); }
  int running() const { return static_cast<int>(running_.size()); }
  int queued() const { return static_cast<int>(queue_.size()); }
  /// The pids of the running tasks.
  std::vector<pid_t> pids() const;
  /// Kills every running task (SIGKILL), reaps it and forgets the queue. Their ends are not reported.
  void KillAll();

 private:
  struct Running {
    Task task;
    pid_t pid = -1;
    int stderr_fd = -1;
    std::chrono::steady_clock::time_point started;
    double limit_s = 0.0;
    bool term_sent = false;
    std::chrono::steady_clock::time_point term_at;
    bool timed_out = false;
    std::string partial_line, last_line;
  };
  TaskEnd Start(Task task);  // a TaskEnd with start_failed when it could not start
  void EndIfSignalled();     // after SIGTERM / SIGINT / SIGHUP: clean up and die of it
  void ReadStderr(Running* r);
  void Finish(Running* r, int status, TaskEnd* end);

  WorkerPoolSettings settings_;
  std::deque<Task> queue_;
  std::vector<Running> running_;
};

/// Blocks SIGTERM, SIGINT and SIGHUP while it lives (delivered when it ends), so that a step that
/// must not be cut in the middle (writing a file and renaming it) completes first.
class DeferTermination {
 public:
  DeferTermination();
  ~DeferTermination();
  DeferTermination(const DeferTermination&) = delete;
  DeferTermination& operator=(const DeferTermination&) = delete;

 private:
  sigset_t saved_;  // the previous signal mask
};

/// An exclusive advisory lock (flock) on the file PATH, created if missing and holding the pid of
/// its owner, kept while the object lives; the file is removed when it is released. A second
/// process (or a second FileLock in this one) does not get it.
class FileLock {
 public:
  explicit FileLock(const std::string& path);  // tries once, never waits
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  bool held() const { return fd_ >= 0; }
  /// When not held: why (the holder's pid, or the error opening PATH).
  const std::string& why_not() const { return why_not_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::string why_not_;
};

}  // namespace roadschool
