// The worker pool: fork + exec with a death signal, non-blocking polls, time
// limits (SIGTERM, then SIGKILL), stderr read line by line, and a handler that
// kills the workers when this process is told to end.

#include "roadschool/core/process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>

extern char** environ;

namespace roadschool {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// the running workers of every pool, for the signal handler (async-signal-safe reads only)
constexpr int kMaxWorkers = 1024;
std::atomic<pid_t> g_workers[kMaxWorkers];
constexpr int kEndSignals[] = {SIGTERM, SIGINT, SIGHUP};
struct sigaction g_previous[3];
bool g_installed[3] = {false, false, false};
int g_pools = 0;

void Register(pid_t pid) {
  for (auto& slot : g_workers) {
    pid_t empty = 0;
    if (slot.compare_exchange_strong(empty, pid)) return;
  }
  // full: the worker still dies with this process through its death signal
}

void Unregister(pid_t pid) {
  for (auto& slot : g_workers) {
    pid_t p = pid;
    if (slot.compare_exchange_strong(p, 0)) return;
  }
}

// files to remove when this process ends of a signal (the held lock files), as C strings
constexpr int kMaxRemovals = 8;
char g_removals[kMaxRemovals][4096];
std::atomic<bool> g_removal_used[kMaxRemovals];

void RemoveAtTermination(const std::string& path, bool add) {
  for (int i = 0; i < kMaxRemovals; ++i) {
    if (add && !g_removal_used[i].load() && path.size() < sizeof g_removals[i]) {
      std::memcpy(g_removals[i], path.c_str(), path.size() + 1);
      g_removal_used[i] = true;
      return;
    }
    if (!add && g_removal_used[i].load() && path == g_removals[i]) {
      g_removal_used[i] = false;
      return;
    }
  }
}

// the end signal received (0: none)
std::atomic<int> g_end_signal{0};

// on SIGTERM / SIGINT / SIGHUP: kill every worker at once; the pool's next poll removes their
// temporary files and the lock files, then lets the signal end the process (a second signal,
// or no poll within 3 s (SIGALRM), ends it at once)
void OnEndSignal(int sig) {
  for (auto& slot : g_workers) {
    const pid_t p = slot.load();
    if (p > 0) kill(p, SIGKILL);
  }
  if (g_end_signal.exchange(sig) != 0) {
    signal(sig, SIG_DFL);
    raise(sig);  // delivered when the handler returns
    return;
  }
  alarm(3);
}

void InstallHandlers() {
  if (g_pools++ > 0) return;
  for (int i = 0; i < 3; ++i) {
    struct sigaction current {};
    sigaction(kEndSignals[i], nullptr, &current);
    // leave alone a signal someone ignores (nohup) or handles
    if (current.sa_handler != SIG_DFL) continue;
    struct sigaction ours {};
    ours.sa_handler = OnEndSignal;
    sigemptyset(&ours.sa_mask);
    ours.sa_flags = SA_RESTART;
    g_installed[i] = sigaction(kEndSignals[i], &ours, &g_previous[i]) == 0;
  }
}

void RestoreHandlers() {
  if (--g_pools > 0) return;
  for (int i = 0; i < 3; ++i) {
    if (g_installed[i]) sigaction(kEndSignals[i], &g_previous[i], nullptr);
    g_installed[i] = false;
  }
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::string TaskEnd::Describe() const {
  if (start_failed) return "could not start: " + stderr_tail;
  std::string s;
  if (timed_out) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", wall_limit_s);
    s = "killed at its wall-clock limit of " + std::string(limit) + " s (ran " + Number(wall_s) + " s)";
  } else if (signal != 0) {
    const char* abbrev = sigabbrev_np(signal);
    const char* text = strsignal(signal);
    s = "killed by " + (abbrev ? "SIG" + std::string(abbrev) : "signal " + std::to_string(signal)) +
        (text ? " (" + std::string(text) + ")" : "") + " after " + Number(wall_s) + " s";
  } else {
    s = "exit code " + std::to_string(exit_code) + " after " + Number(wall_s) + " s";
  }
  if (!stderr_tail.empty()) s += ": " + stderr_tail;
  return s;
}

WorkerPool::WorkerPool(const WorkerPoolSettings& settings) : settings_(settings) {
  if (settings_.max_jobs < 1) settings_.max_jobs = 1;
  InstallHandlers();
}

WorkerPool::~WorkerPool() {
  EndIfSignalled();  // a signal taken since the last poll still ends the process
  KillAll();
  RestoreHandlers();
}

void WorkerPool::Add(Task task) { queue_.push_back(std::move(task)); }

std::vector<pid_t> WorkerPool::pids() const {
  std::vector<pid_t> out;
  for (const Running& r : running_) out.push_back(r.pid);
  return out;
}

TaskEnd WorkerPool::Start(Task task) {
  TaskEnd failed;
  failed.id = task.id;
  failed.start_failed = true;
  if (task.argv.empty()) {
    failed.stderr_tail = "no program given";
    return failed;
  }
  // everything the child needs, built before the fork (the child only calls async-signal-safe functions)
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  for (const std::string& kv : task.env) {
    const std::string name = kv.substr(0, kv.find('=') + 1);
    std::erase_if(env, [&](const std::string& e) { return e.compare(0, name.size(), name) == 0; });
    env.push_back(kv);
  }
  std::vector<char*> argv, envp;
  for (std::string& a : task.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  int err[2], exec_err[2];
  if (pipe2(err, O_CLOEXEC) != 0) {
    failed.stderr_tail = std::string("pipe: ") + std::strerror(errno);
    return failed;
  }
  if (pipe2(exec_err, O_CLOEXEC) != 0) {
    failed.stderr_tail = std::string("pipe: ") + std::strerror(errno);
    close(err[0]);
    close(err[1]);
    return failed;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    // the child: die with the parent, and not at all if it is already gone
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(err[1], STDERR_FILENO);
    if (task.stdout_to_stderr) dup2(err[1], STDOUT_FILENO);
    execve(argv[0], argv.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] const ssize_t n = write(exec_err[1], &e, sizeof e);
    _exit(127);
  }
  close(err[1]);
  close(exec_err[1]);
  if (pid < 0) {
    failed.stderr_tail = std::string("fork: ") + std::strerror(errno);
    close(err[0]);
    close(exec_err[0]);
    return failed;
  }
  Register(pid);
  // the exec's outcome: the pipe closes on success, carries errno on failure
  int e = 0;
  ssize_t n;
  do {
    n = read(exec_err[0], &e, sizeof e);
  } while (n < 0 && errno == EINTR);
  close(exec_err[0]);
  if (n == static_cast<ssize_t>(sizeof e)) {
    int status;
    waitpid(pid, &status, 0);
    Unregister(pid);
    close(err[0]);
    failed.pid = pid;
    failed.stderr_tail = task.argv[0] + ": " + std::strerror(e);
    return failed;
  }
  fcntl(err[0], F_SETFL, fcntl(err[0], F_GETFL) | O_NONBLOCK);
  Running r;
  r.limit_s = task.wall_limit_s < 0 ? settings_.wall_limit_s : task.wall_limit_s;
  r.task = std::move(task);
  r.pid = pid;
  r.stderr_fd = err[0];
  r.started = Clock::now();
  running_.push_back(std::move(r));
  TaskEnd started;
  started.pid = pid;
  return started;
}

void WorkerPool::ReadStderr(Running* r) {
  // non-blocking: what is there now (a grandchild may keep the pipe open after the task ended)
  char buf[4096];
  for (;;) {
    const ssize_t n = read(r->stderr_fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    r->partial_line.append(buf, static_cast<size_t>(n));
    size_t nl;
    while ((nl = r->partial_line.find('\n')) != std::string::npos) {
      const std::string line = r->partial_line.substr(0, nl + 1);
      r->partial_line.erase(0, nl + 1);
      if (settings_.forward_stderr) {
        [[maybe_unused]] const ssize_t w = write(STDERR_FILENO, line.data(), line.size());
      }
      if (line.find_first_not_of(" \t\r\n") != std::string::npos)
        r->last_line = line.substr(0, line.size() - 1);
    }
  }
}

void WorkerPool::Finish(Running* r, int status, TaskEnd* end) {
  ReadStderr(r);
  if (!r->partial_line.empty()) {
    if (settings_.forward_stderr) {
      const std::string line = r->partial_line + "\n";
      [[maybe_unused]] const ssize_t w = write(STDERR_FILENO, line.data(), line.size());
    }
    if (r->partial_line.find_first_not_of(" \t\r\n") != std::string::npos) r->last_line = r->partial_line;
  }
  close(r->stderr_fd);
  r->stderr_fd = -1;
  end->id = r->task.id;
  end->pid = r->pid;
  end->wall_s = SecondsSince(r->started);
  end->wall_limit_s = r->limit_s;
  end->timed_out = r->timed_out;
  if (WIFEXITED(status)) {
    end->exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    end->signal = WTERMSIG(status);
  }
  while (!r->last_line.empty() && (r->last_line.back() == '\r' || r->last_line.back() == ' '))
    r->last_line.pop_back();
  end->stderr_tail = r->last_line.substr(0, 400);
  if (!end->ok()) {
    const std::string pid = std::to_string(r->pid);
    for (std::string tmp : r->task.outputs) {
      const size_t at = tmp.find("{pid}");
      if (at == std::string::npos) {
        tmp += ".tmp." + pid;
      } else {
        tmp.replace(at, 5, pid);
      }
      std::remove(tmp.c_str());
    }
  }
}

void WorkerPool::EndIfSignalled() {
  const int sig = g_end_signal.load();
  if (sig == 0) return;
  // told to end: reap the killed workers (their temporaries go), remove the lock files, die of it
  KillAll();
  for (int i = 0; i < kMaxRemovals; ++i) {
    if (g_removal_used[i].load()) unlink(g_removals[i]);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

std::vector<TaskEnd> WorkerPool::Poll() {
  EndIfSignalled();
  std::vector<TaskEnd> ends;
  // start what fits
  while (!queue_.empty() && static_cast<int>(running_.size()) < settings_.max_jobs) {
    Task task = std::move(queue_.front());
    queue_.pop_front();
    TaskEnd e = Start(std::move(task));
    if (e.start_failed) ends.push_back(std::move(e));
  }
  // reap the ended, stop those past their limit
  for (size_t i = 0; i < running_.size();) {
    Running& r = running_[i];
    ReadStderr(&r);
    siginfo_t info{};
    // peek without reaping, so that the signal handler never kills a pid already given back
    if (waitid(P_PID, static_cast<id_t>(r.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == r.pid) {
      Unregister(r.pid);
      int status = 0;
      waitpid(r.pid, &status, 0);
      TaskEnd end;
      Finish(&r, status, &end);
      ends.push_back(std::move(end));
      running_.erase(running_.begin() + static_cast<long>(i));
      continue;
    }
    if (r.limit_s > 0 && SecondsSince(r.started) > r.limit_s) {
      if (!r.term_sent) {
        kill(r.pid, SIGTERM);
        r.term_sent = true;
        r.timed_out = true;
        r.term_at = Clock::now();
      } else if (SecondsSince(r.term_at) > settings_.term_grace_s) {
        kill(r.pid, SIGKILL);
      }
    }
    ++i;
  }
  return ends;
}

std::vector<TaskEnd> WorkerPool::Wait() {
  for (;;) {
    std::vector<TaskEnd> ends = Poll();
    if (!ends.empty() || Done()) return ends;
    std::this_thread::sleep_for(std::chrono::duration<double>(settings_.poll_interval_s));
  }
}

void WorkerPool::KillAll() {
  queue_.clear();
  for (Running& r : running_) {
    kill(r.pid, SIGKILL);
    int status = 0;
    waitpid(r.pid, &status, 0);
    Unregister(r.pid);
    r.timed_out = false;
    TaskEnd ignored;
    Finish(&r, status, &ignored);  // closes its pipe, removes its temporary files
  }
  running_.clear();
}

DeferTermination::DeferTermination() {
  sigset_t block;
  sigemptyset(&block);
  for (int s : kEndSignals) sigaddset(&block, s);
  pthread_sigmask(SIG_BLOCK, &block, &saved_);
}

DeferTermination::~DeferTermination() { pthread_sigmask(SIG_SETMASK, &saved_, nullptr); }

FileLock::FileLock(const std::string& path) : path_(path) {
  for (int attempt = 0; attempt < 10; ++attempt) {
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      why_not_ = std::string("cannot create ") + path + ": " + std::strerror(errno);
      return;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
      const std::string holder = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
      why_not_ = holder.empty() ? "another process holds " + path : "process " + holder + " holds " + path;
      close(fd);
      return;
    }
    // the file may have been removed by its previous holder between our open and our lock: retry
    struct stat ours {
    }, now{};
    if (fstat(fd, &ours) == 0 && stat(path.c_str(), &now) == 0 && ours.st_ino == now.st_ino &&
        ours.st_dev == now.st_dev) {
      const std::string pid = std::to_string(getpid());
      // the holder's pid, for the message a second process gets
      [[maybe_unused]] const bool noted = ftruncate(fd, 0) == 0 && pwrite(fd, pid.data(), pid.size(), 0) > 0;
      fd_ = fd;
      RemoveAtTermination(path_, true);
      return;
    }
    close(fd);
  }
  why_not_ = "cannot lock " + path;
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  RemoveAtTermination(path_, false);
  unlink(path_.c_str());  // while still holding it, so that no one locks a file about to go
  close(fd_);
}

}  // namespace roadschool
