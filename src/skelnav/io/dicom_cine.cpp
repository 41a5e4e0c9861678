#include "skelnav/io/dicom_cine.hpp"

#include <gdcmDataSet.h>
#include <gdcmReader.h>
#include <gdcmTag.h>

#include <cstdlib>

namespace skelnav {

namespace {

// The text of an element (trailing spaces and NULs dropped); empty when absent.
std::string text_of(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(tag)) return "";
  const gdcm::ByteValue* v = ds.GetDataElement(tag).GetByteValue();
  if (v == nullptr) return "";
  std::string s(v->GetPointer(), v->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

}  // namespace

std::string dicom_cine_frames(const std::filesystem::path& path) {
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010))) return "";
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const long frames = std::strtol(text_of(ds, gdcm::Tag(0x0028, 0x0008)).c_str(), nullptr, 10);
  if (frames <= 1) return "";
  const std::string frame_time = text_of(ds, gdcm::Tag(0x0018, 0x1063));
  const bool time_vector = ds.FindDataElement(gdcm::Tag(0x0018, 0x1065));
  if (frame_time.empty() && !time_vector) return "";
  // Enhanced (multi-frame) CT/MR: each frame has its position in the per-frame groups.
  if (ds.FindDataElement(gdcm::Tag(0x5200, 0x9230))) return "";
  if (!text_of(ds, gdcm::Tag(0x0018, 0x0088)).empty()) return "";
  const std::string n = std::to_string(frames);
  if (!frame_time.empty())
    return "its " + n + " frames are " + frame_time + " ms apart in time (NumberOfFrames " + n +
           ", FrameTime (0018,1063) " + frame_time + " ms) and have no positions in space";
  return "its " + n + " frames follow one another in time (NumberOfFrames " + n +
         ", a FrameTimeVector (0018,1065)) and have no positions in space";
}

}  // namespace skelnav
