// A multi-frame DICOM whose frames follow one another in time (an XA cine): GDCM reads its
// Frame Time (ms) as the slice spacing (mm). It is refused as a cine, not read as a volume.

#include "skelnav/io/dicom_cine.hpp"

#include <gdcmImageWriter.h>
#include <gdcmUIDGenerator.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "dicom_elements.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

using testing::insert_text;

// An 8x6 uint16 image of `frames` frames; with a FrameTime of 33 ms when `cine`.
void write_multiframe(const fs::path& path, unsigned frames, bool cine) {
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  image.SetNumberOfDimensions(3);
  const unsigned dims[3] = {8, 6, frames};
  image.SetDimensions(dims);
  image.SetPixelFormat(gdcm::PixelFormat(gdcm::PixelFormat::UINT16));
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  std::vector<uint16_t> pixels(8 * 6 * frames);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint16_t>(i);
  gdcm::DataElement pixel_data(gdcm::Tag(0x7fe0, 0x0010));
  pixel_data.SetByteValue(reinterpret_cast<const char*>(pixels.data()), static_cast<uint32_t>(pixels.size() * 2));
  image.SetDataElement(pixel_data);

  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  gdcm::UIDGenerator uid;
  insert_text(ds, 0x0008, 0x0016, gdcm::VR::UI, gdcm::MediaStorage::GetMSString(gdcm::MediaStorage::XRayAngiographicImageStorage));
  insert_text(ds, 0x0008, 0x0018, gdcm::VR::UI, uid.Generate());
  insert_text(ds, 0x0020, 0x000d, gdcm::VR::UI, uid.Generate());
  insert_text(ds, 0x0020, 0x000e, gdcm::VR::UI, uid.Generate());
  insert_text(ds, 0x0008, 0x0060, gdcm::VR::CS, "XA");
  if (cine) {
    insert_text(ds, 0x0018, 0x1063, gdcm::VR::DS, "33");
    // Frame Increment Pointer -> Frame Time (an AT value: group then element, little-endian).
    const char frame_time_tag[4] = {0x18, 0x00, 0x63, 0x10};
    gdcm::DataElement pointer(gdcm::Tag(0x0028, 0x0009));
    pointer.SetVR(gdcm::VR::AT);
    pointer.SetByteValue(frame_time_tag, 4);
    ds.Replace(pointer);
  }
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

TEST(Dicom, CineSeriesIsRefusedAsNotAVolume) {
  const fs::path dir = testing::scratch_dir();
  fs::create_directories(dir / "cine");
  const fs::path file = dir / "cine" / "run.dcm";
  write_multiframe(file, 5, true);
  EXPECT_NE(dicom_cine_frames(file).find("its 5 frames are 33 ms apart in time"), std::string::npos)
      << dicom_cine_frames(file);
  for (const fs::path& input : {file, dir / "cine"}) {
    SCOPED_TRACE(input.string());
    try {
      read_scan(input);
      FAIL() << "a cine was read as a volume";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("is a cine (time) series, not a volume: its 5 frames are 33 ms apart in time"),
                std::string::npos)
          << m;
    }
  }
  // `info` describes it, with a note.
  const ImageInfo info = read_image_info(dir / "cine");
  ASSERT_EQ(info.notes.size(), 1u);
  EXPECT_NE(info.notes[0].find("note: a cine (time) series, not a volume"), std::string::npos) << info.notes[0];
  // The CLI: exit status 2, no output file.
  const auto r = testing::run_cli("region '" + (dir / "cine").string() + "' --auto-lumen -o '" +
                                  (dir / "out.nrrd").string() + "'");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("cine (time) series"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.nrrd"));
}

TEST(Dicom, MultiFrameWithoutFrameTimeIsNotACine) {
  const fs::path dir = testing::scratch_dir();
  write_multiframe(dir / "frames.dcm", 4, false);
  EXPECT_EQ(dicom_cine_frames(dir / "frames.dcm"), "");
  write_multiframe(dir / "single.dcm", 1, true);
  EXPECT_EQ(dicom_cine_frames(dir / "single.dcm"), "");
}

}  // namespace
}  // namespace skelnav
