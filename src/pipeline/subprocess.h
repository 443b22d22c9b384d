#pragma once
// Child processes for wedges: argv arrays only (posix_spawnp), never a shell string, so no value of
// a scene or a wedge file is ever interpreted by a shell.
#include <sys/types.h>

#include <string>
#include <vector>

#include "core/result.h"

namespace molten {

struct ProcessOutput {
  int exitCode = 0;  ///< the exit status, or 128 + signal for a child killed by a signal
  std::string out, err;
};

/// Runs argv[0] (searched on PATH) to completion, capturing stdout and stderr. An Error only when
/// it cannot be started at all (not installed: "NAME: not found on PATH").
Result<ProcessOutput> runProcess(const std::vector<std::string>& argv);

/// Starts argv[0] with stdout and stderr appended to logFile; returns its pid.
Result<pid_t> spawnLogged(const std::vector<std::string>& argv, const std::string& logFile);

/// Whether a program of that name is on PATH (an executable file).
bool onPath(const std::string& program);

/// Exit status of a waitpid() status word, 128 + signal for a signalled child.
int exitCodeOf(int waitStatus);

}  // namespace molten
