#include "skelnav/io/library_quiet.hpp"

#include <gdcmTrace.h>
#include <itkObject.h>
#include <itkOutputWindow.h>

#include <mutex>

namespace skelnav::detail {

namespace {

// An output window that drops what ITK would print (its warnings and debug text).
class DroppingOutputWindow : public itk::OutputWindow {
 public:
  using Self = DroppingOutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  static Pointer New() {
    Pointer p = new Self;
    p->UnRegister();
    return p;
  }
  void DisplayText(const char*) override {}
  void DisplayErrorText(const char*) override {}
  void DisplayWarningText(const char*) override {}
  void DisplayGenericOutputText(const char*) override {}
  void DisplayDebugText(const char*) override {}
};

}  // namespace

void silence_library_warnings() {
  static std::once_flag once;
  std::call_once(once, [] {
    itk::Object::GlobalWarningDisplayOff();
    itk::OutputWindow::SetInstance(DroppingOutputWindow::New());
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    gdcm::Trace::DebugOff();
  });
}

}  // namespace skelnav::detail
