// A real motionedit-server process for the end-to-end tests: started on
// loopback with port 0 (the ports it bound are read from its log), stopped
// with a signal. Not thread-safe; one test thread drives it.
#ifndef MOTIONEDIT_TESTS_SERVER_TEST_PROCESS_H_
#define MOTIONEDIT_TESTS_SERVER_TEST_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace motionedit::testing {

class ServerProcess {
 public:
  // Starts the server with `args` (plus --listen/--metrics_listen on port 0)
  // and `env` ("NAME=value"); waits until it has logged its port and
  // `until` (false if it exits first, or after 30 s).
  bool Start(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
             const std::string& until = "motionedit-server: ready");
  ~ServerProcess();

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int metrics_port() const { return metrics_port_; }
  pid_t pid() const { return pid_; }
  std::string log() const;
  // Waits until the log holds `text` (each line wakes it); false if the
  // server exits first or after `limit`. For lines written after a reply.
  bool WaitForLog(const std::string& text, std::chrono::seconds limit = std::chrono::seconds(20));
  // Sends `sig` and waits for the exit; returns the exit status (-1 on a crash).
  int Signal(int sig, int timeout_s = 30);

 private:
  pid_t pid_ = -1;
  int port_ = 0, metrics_port_ = 0;
  int fd_ = -1;
  std::thread reader_;
  mutable std::mutex mu_;
  std::condition_variable cv_;  // each chunk of log, and its end
  std::string log_;
  bool eof_ = false;
};

// A loopback TCP port that was free a moment ago.
int FreeTcpPort();
// GET http://127.0.0.1:port/metrics via curl.
std::string ScrapeMetrics(int port);
// The value of a metric line "name{labels} value" (labels as written), or -1.
double MetricValue(const std::string& scrape, const std::string& series);

}  // namespace motionedit::testing

#endif  // MOTIONEDIT_TESTS_SERVER_TEST_PROCESS_H_
