#pragma once
// Child processes for crash tests (the train worker, `come export`) and the distributed test.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace come::test {

struct Child {
    pid_t pid = -1;
    int out = -1;  // the child's stdout (read end)
};

// fork + exec of `argv` with `env` ("NAME=value") added to this process's environment; the
// child's stdout is a pipe, its stderr is inherited.
inline Child spawnChild(const std::vector<std::string>& argv,
                        const std::vector<std::string>& env = {}) {
    int fds[2];
    if (::pipe(fds) != 0) return {};
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(fds[1], STDOUT_FILENO);
        ::close(fds[0]);
        ::close(fds[1]);
        for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
        ::execv(args[0], args.data());
        ::_exit(127);
    }
    ::close(fds[1]);
    return {pid, fds[0]};
}

// Reads the child's stdout until `word` appears on a line, EOF, or the timeout; true if seen.
inline bool waitForLine(const Child& child, const std::string& word, int timeoutMs) {
    std::string buffer;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (std::chrono::steady_clock::now() < deadline) {
        pollfd p{child.out, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        char chunk[256];
        const ssize_t n = ::read(child.out, chunk, sizeof chunk);
        if (n <= 0) return false;
        buffer.append(chunk, static_cast<size_t>(n));
        if (buffer.find(word + "\n") != std::string::npos) return true;
    }
    return false;
}

// Waits for the child to exit (SIGKILL after the timeout); returns the wait status.
inline int waitChild(Child& child, int timeoutMs) {
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (true) {
        const pid_t r = ::waitpid(child.pid, &status, WNOHANG);
        if (r == child.pid) break;
        if (std::chrono::steady_clock::now() > deadline) {
            ::kill(child.pid, SIGKILL);
            ::waitpid(child.pid, &status, 0);
            break;
        }
        // Drain stdout so that a chatty child never blocks on a full pipe.
        char sink[256];
        pollfd p{child.out, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0) (void)::read(child.out, sink, sizeof sink);
    }
    ::close(child.out);
    child.out = -1;
    return status;
}

inline bool exitedCleanly(int status) {
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace come::test
