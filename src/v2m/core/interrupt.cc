#include "v2m/core/interrupt.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <string>

namespace v2m {

namespace {

std::atomic<int> received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch lock-free atomics");

extern "C" void OnInterrupt(int signal) { received_signal.store(signal); }

}  // namespace

Interrupted::Interrupted(int signal)
    : Error(std::string("interrupted by ") + (signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal") +
            "; rerun the same command to resume"),
      signal_(signal) {}

void InstallInterruptHandler() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal takes the default action: stop at once
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return received_signal.load(); }

void ThrowIfInterrupted() {
  if (const int s = received_signal.load()) throw Interrupted(s);
}

}  // namespace v2m
