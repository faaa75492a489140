// Runs one of the project's programs as a person would (through sh, no standard input), optionally
// sending SIGINT after a delay; returns its exit code and its output: stdout and stderr together,
// or stdout alone (`Output::kStdout`, for a program's JSON).
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <functional>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace cdpr::test {

struct ProgramResult {
  int exit_code = -1;  // -1: killed by a signal
  std::string out;
};

enum class Output { kBoth, kStdout };

// The same with `during(pid)` run while the program runs (signals, stalls), before its output is read.
inline ProgramResult run_program_with(const std::string& program, const std::string& args,
                                      const std::function<void(pid_t)>& during, Output output = Output::kBoth) {
  int pipefd[2];
  EXPECT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipefd[1], 1);
    if (output == Output::kBoth) dup2(pipefd[1], 2);
    close(pipefd[0]);
    const std::string cmd =
        "exec " + program + " " + args + " < /dev/null" + (output == Output::kStdout ? " 2>/dev/null" : "");
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipefd[1]);
  if (during) during(pid);
  ProgramResult r;
  char buf[4096];
  ssize_t n;
  while ((n = read(pipefd[0], buf, sizeof buf)) > 0) r.out.append(buf, static_cast<size_t>(n));
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline ProgramResult run_program(const std::string& program, const std::string& args, double interrupt_after_s = 0.0,
                                 Output output = Output::kBoth) {
  std::function<void(pid_t)> interrupt;
  if (interrupt_after_s > 0)
    interrupt = [interrupt_after_s](pid_t pid) {
      std::this_thread::sleep_for(std::chrono::duration<double>(interrupt_after_s));
      kill(pid, SIGINT);
    };
  return run_program_with(program, args, interrupt, output);
}

}  // namespace cdpr::test
