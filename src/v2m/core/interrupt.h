// Graceful interruption of long runs (Ctrl-C).
//
// InstallInterruptHandler() makes the first SIGINT or SIGTERM only set a flag
// — the default action comes back at once, so a second one kills the process
// — and the long loops check the flag at points where stopping leaves
// nothing half done (a reference frame finished, a texturing step finished):
// ThrowIfInterrupted() throws Interrupted there. `video2mesh run` catches
// it after the stage runner has discarded the stage's temporary folder and
// marked the stage "failed" in the manifest, and exits with 130 (128 + SIGINT)
// so that the next run resumes at that stage.
#pragma once

#include "v2m/core/error.h"

namespace v2m {

class Interrupted : public Error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

void InstallInterruptHandler();
// 0 when no signal arrived since the handler was installed, else its number.
int InterruptSignal();
// Throws Interrupted when a signal arrived; otherwise does nothing.
void ThrowIfInterrupted();

}  // namespace v2m
