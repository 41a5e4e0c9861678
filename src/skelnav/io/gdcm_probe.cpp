// GDCM's image reader run on files in a child process (see the header).

#include "skelnav/io/gdcm_probe.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include "skelnav/core/error.hpp"

// GDCM (private to io/)
#include <gdcmImageReader.h>

namespace skelnav::detail {
namespace {

// In the child: GDCM's assertion text goes nowhere, and a crash ends the child by its signal
// (not through a handler the parent installed, such as a fuzzer's); only the exit status tells.
void prepare_child() {
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) {
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) signal(sig, SIG_DFL);
}

void read_with_gdcm(const std::string& file) {
  try {
    gdcm::ImageReader reader;
    reader.SetFileName(file.c_str());
    reader.Read();
  } catch (...) {
  }
}

// Whether the child, once ended, ended abnormally: by a signal, or with any exit status but the
// 0 it exits with (a sanitizer's report exits with its own).
bool ended_abnormally(pid_t child) {
  int status = 0;
  while (waitpid(child, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0);
}

InputError aborts_on(const std::string& file) {
  return InputError("cannot read DICOM file " + file +
                    ": the DICOM library (GDCM) aborts on it (a damaged or incomplete copy); copy it again, or "
                    "remove it from the folder");
}

}  // namespace

void require_gdcm_survives(const std::filesystem::path& file) {
  const pid_t child = fork();
  if (child < 0) return;
  if (child == 0) {
    prepare_child();
    read_with_gdcm(file.string());
    _exit(0);  // (no destructors, atexit handlers or buffered output of the parent's)
  }
  if (ended_abnormally(child)) throw aborts_on(file.string());
}

GdcmSeriesProbe::GdcmSeriesProbe(std::vector<std::string> files) : files_(std::move(files)) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    ended_ = true;
    survived_ = files_.size();
    return;
  }
  child_ = fork();
  if (child_ < 0) {  // (unguarded)
    close(fds[0]);
    close(fds[1]);
    ended_ = true;
    survived_ = files_.size();
    return;
  }
  if (child_ == 0) {
    close(fds[0]);
    prepare_child();
    for (const std::string& file : files_) {
      read_with_gdcm(file);
      const char done = 1;
      if (write(fds[1], &done, 1) != 1) _exit(0);  // (the parent stopped listening)
    }
    _exit(0);
  }
  close(fds[1]);
  from_child_ = fds[0];
}

GdcmSeriesProbe::~GdcmSeriesProbe() {
  if (from_child_ >= 0) close(from_child_);
  if (child_ > 0 && !ended_) {
    kill(child_, SIGKILL);
    ended_abnormally(child_);
  }
}

void GdcmSeriesProbe::require_survived(size_t f) {
  std::lock_guard<std::mutex> lock(mutex_);
  char done[4096];
  while (survived_ <= f && !ended_) {
    const ssize_t n = read(from_child_, done, sizeof done);
    if (n > 0) {
      survived_ += static_cast<size_t>(n);
    } else if (n == 0 || errno != EINTR) {
      ended_ = true;
      crashed_ = ended_abnormally(child_);
    }
  }
  if (survived_ <= f && crashed_) throw aborts_on(files_[survived_]);
}

}  // namespace skelnav::detail
