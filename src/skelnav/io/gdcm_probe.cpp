// GDCM's image reader run on a file in a child process (see the header).

#include "skelnav/io/gdcm_probe.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include "skelnav/core/error.hpp"

// GDCM (private to io/)
#include <gdcmImageReader.h>

namespace skelnav::detail {

void require_gdcm_survives(const std::filesystem::path& file) {
  const pid_t child = fork();
  if (child < 0) return;  // (no process to spare: the read goes on unguarded)
  if (child == 0) {
    // The child: GDCM's assertion text goes nowhere; only the exit status tells.
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
    }
    try {
      gdcm::ImageReader reader;
      reader.SetFileName(file.c_str());
      reader.Read();
    } catch (...) {
    }
    _exit(0);  // (no destructors, atexit handlers or buffered output of the parent's)
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0)
    if (errno != EINTR) return;
  if (WIFSIGNALED(status))
    throw InputError("cannot read DICOM file " + file.string() +
                     ": the DICOM library (GDCM) aborts on it (a damaged or incomplete copy); copy it again, or "
                     "remove it from the folder");
}

}  // namespace skelnav::detail
