// gridrl sweep JOBS: many gridrl commands (seeds, cases, settings) as independent jobs, spread
// over the processes of an MPI launch (docs/distributed.md) and run J at a time in each.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/error.h"
#include "dist/world.h"

extern char** environ;

namespace gridrl::app {
namespace {

struct SweepOptions {
  std::string jobs_file;
  std::string logs = "sweep-logs";
  int parallel = 1;
};

struct Job {
  int number = 0;  // 1-based, the job's line order
  int line = 0;    // in the jobs file
  std::vector<std::string> args;
};

// A line's words: whitespace separates them; '...' and "..." quote, backslash escapes.
std::vector<std::string> split_words(const std::string& text, const std::string& where) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) {
        quote = 0;
      } else if (c == '\\' && quote == '"' && i + 1 < text.size()) {
        word += text[++i];
      } else {
        word += c;
      }
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == '\\' && i + 1 < text.size()) {
      word += text[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote != 0) throw Error(where + ": unterminated " + std::string(1, quote) + " quote");
  if (in_word) words.push_back(word);
  return words;
}

// One job per line that is not empty or a # comment: gridrl's arguments without "gridrl".
std::vector<Job> read_jobs(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open the jobs file " + path);
  std::vector<Job> jobs;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    const std::string where = path + ":" + std::to_string(line);
    std::vector<std::string> words = split_words(text, where);
    if (words.empty() || words[0].rfind('#', 0) == 0) continue;
    if (words[0] == "gridrl") words.erase(words.begin());
    if (words.empty()) throw Error(where + ": 'gridrl' without a command");
    if (words[0] == "sweep") throw Error(where + ": a job cannot be another sweep");
    jobs.push_back({static_cast<int>(jobs.size()) + 1, line, words});
  }
  if (jobs.empty()) throw Error(path + " holds no jobs (one gridrl command per line)");
  return jobs;
}

// This process's environment without the MPI launcher's variables: a job is a run of its
// own, not a member of the launch (a `train` job would otherwise join it).
std::vector<std::string> job_environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string var = *e;
    bool launcher = false;
    for (const char* prefix : {"OMPI_", "PMIX_", "PMI_"}) launcher |= var.rfind(prefix, 0) == 0;
    if (!launcher) env.push_back(var);
  }
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& words) {
  std::vector<char*> out;
  for (std::string& w : words) out.push_back(w.data());
  out.push_back(nullptr);
  return out;
}

std::string command_text(const Job& job) {
  std::string s = "gridrl";
  for (const std::string& a : job.args) s += " " + a;
  return s;
}

// Starts `job` as a child gridrl writing stdout and stderr to `log`; returns its pid.
pid_t start(const Job& job, const std::string& log, std::vector<std::string>& env) {
  std::vector<std::string> argv = {std::filesystem::read_symlink("/proc/self/exe").string()};
  argv.insert(argv.end(), job.args.begin(), job.args.end());
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  std::vector<char*> a = c_strings(argv), e = c_strings(env);
  const int rc = posix_spawn(&pid, a[0], &files, nullptr, a.data(), e.data());
  posix_spawn_file_actions_destroy(&files);
  if (rc != 0)
    throw Error("cannot start job " + std::to_string(job.number) + ": " + std::strerror(rc));
  return pid;
}

struct Running {
  const Job* job;
  std::chrono::steady_clock::time_point started;
};

int run_sweep(const SweepOptions& o) {
  const std::vector<Job> jobs = read_jobs(o.jobs_file);
  const Communicator& comm = dist::world();
  std::filesystem::create_directories(o.logs);
  std::vector<std::string> env = job_environment();
  const std::string who =
      comm.size() > 1 ? "sweep[" + std::to_string(comm.rank()) + "]" : std::string("sweep");
  const int total = static_cast<int>(jobs.size());
  std::vector<const Job*> mine;  // job i (from 1) goes to process (i - 1) mod P
  for (const Job& j : jobs) {
    if ((j.number - 1) % comm.size() == comm.rank()) mine.push_back(&j);
  }
  std::map<pid_t, Running> running;
  std::vector<int> failed;
  size_t next = 0;
  while (next < mine.size() || !running.empty()) {
    while (next < mine.size() && static_cast<int>(running.size()) < o.parallel) {
      const Job& j = *mine[next++];
      const std::string log = o.logs + "/job-" + std::to_string(j.number) + ".log";
      running[start(j, log, env)] = {&j, std::chrono::steady_clock::now()};
      std::fprintf(stderr, "%s: job %d/%d started (log %s): %s\n", who.c_str(), j.number, total,
                   log.c_str(), command_text(j).c_str());
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw Error(std::string("waiting for the sweep's jobs: ") + std::strerror(errno));
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Job& j = *it->second.job;
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.started)
            .count();
    running.erase(it);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) failed.push_back(j.number);
    std::fprintf(stderr, "%s: job %d/%d %s in %.1f s\n", who.c_str(), j.number, total,
                 ok ? "done"
                    : (WIFEXITED(status) ? "FAILED with exit " + std::to_string(WEXITSTATUS(status))
                                         : std::string("KILLED by a signal"))
                          .c_str(),
                 s);
  }
  if (failed.empty()) return 0;
  std::string list;
  for (int n : failed) list += (list.empty() ? "" : ", ") + std::to_string(n);
  std::fprintf(stderr, "%s: %zu of %zu jobs failed: %s (their logs in %s say why)\n", who.c_str(),
               failed.size(), mine.size(), list.c_str(), o.logs.c_str());
  return 1;
}

}  // namespace

void register_sweep(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run many gridrl commands as independent jobs: JOBS holds one per line (its arguments,\n"
      "\"gridrl\" optional; # starts a comment; quotes as in a shell). Started by mpirun -np P\n"
      "or srun, job i (from 1) runs in process (i - 1) mod P, so the jobs spread over a\n"
      "cluster's nodes; each is a run of its own (a train job is not distributed). Its output\n"
      "goes to LOGS/job-I.log. Exit 0 when every job of this process succeeded.");
  cmd->add_option("jobs", o->jobs_file, "File of jobs, one gridrl command per line")->required();
  cmd->add_option("--logs", o->logs, "Directory of the jobs' logs (created)")
      ->capture_default_str();
  cmd->add_option("--parallel", o->parallel, "Jobs at a time in each process")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->callback([o, exit_code] { *exit_code = run_sweep(*o); });
}

}  // namespace gridrl::app
