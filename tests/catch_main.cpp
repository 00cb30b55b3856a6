// The test runner's main. Why SIGPIPE is ignored: tests act as HTTP clients of a daemon that may
// close a connection while the client still sends (a refused upload, a request cut at its
// deadline). A real client sees EPIPE and reads the answer or the closed connection; with the
// default action the whole test process would die instead of reporting a result.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <csignal>

int main(int argc, char* argv[]) {
  std::signal(SIGPIPE, SIG_IGN);
  return Catch::Session().run(argc, argv);
}
