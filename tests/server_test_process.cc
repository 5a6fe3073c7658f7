#include "tests/server_test_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <regex>
#include <sstream>

#include <netinet/in.h>
#include <sys/socket.h>

#include "tests/test_util.h"

namespace motionedit::testing {

// (prometheus-cpp's exposer cannot bind port 0, so the tests choose its port.)
int FreeTcpPort() {
  int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

bool ServerProcess::Start(const std::vector<std::string>& args, const std::vector<std::string>& env,
                          const std::string& until) {
  int pipefd[2];
  if (pipe(pipefd) != 0) return false;
  std::vector<std::string> argv_s = {BinaryPath("motionedit-server"), "--listen=127.0.0.1:0",
                                     "--metrics_listen=127.0.0.1:" + std::to_string(FreeTcpPort())};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  pid_ = fork();
  if (pid_ == 0) {
    dup2(pipefd[1], 2);
    dup2(pipefd[1], 1);
    close(pipefd[0]);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipefd[1]);
  fd_ = pipefd[0];
  reader_ = std::thread([this] {
    char buf[4096];
    ssize_t n;
    while ((n = read(fd_, buf, sizeof buf)) > 0) {
      std::lock_guard<std::mutex> l(mu_);
      log_.append(buf, n);
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> l(mu_);
    eof_ = true;  // the server closed its output: it has exited
    cv_.notify_all();
  });
  // Waits on the log (each line wakes it), not on time; 30 s against a hang.
  const std::regex listening(R"(listening on [0-9.]+:([0-9]+) \(metrics on (?:[0-9.]+:([0-9]+)|\(off\))\))");
  std::unique_lock<std::mutex> l(mu_);
  const bool seen = cv_.wait_for(l, std::chrono::seconds(30), [&] {
    std::smatch m;
    if (port_ == 0 && std::regex_search(log_, m, listening)) {
      port_ = std::stoi(m[1]);
      metrics_port_ = m[2].matched ? std::stoi(m[2]) : 0;
    }
    return eof_ || (port_ > 0 && log_.find(until) != std::string::npos);
  });
  if (seen && !eof_) return true;
  l.unlock();
  if (eof_) {
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  return false;
}

bool ServerProcess::WaitForLog(const std::string& text, std::chrono::seconds limit) {
  std::unique_lock<std::mutex> l(mu_);
  return cv_.wait_for(l, limit, [&] { return eof_ || log_.find(text) != std::string::npos; }) &&
         log_.find(text) != std::string::npos;
}

std::string ServerProcess::log() const {
  std::lock_guard<std::mutex> l(mu_);
  return log_;
}

int ServerProcess::Signal(int sig, int timeout_s) {
  if (pid_ <= 0) return -1;
  kill(pid_, sig);
  for (int i = 0; i < timeout_s * 20; ++i) {
    int status;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (reader_.joinable()) reader_.join();
  if (fd_ >= 0) close(fd_);
}

std::string ScrapeMetrics(int port) {
  std::string out;
  RunCommand("curl -s --max-time 10 http://127.0.0.1:" + std::to_string(port) + "/metrics", &out);
  return out;
}

double MetricValue(const std::string& scrape, const std::string& series) {
  std::istringstream in(scrape);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(series + " ", 0) == 0) return std::atof(line.c_str() + series.size() + 1);
  }
  return -1;
}

}  // namespace motionedit::testing
