// The series of a DICOM folder from the files' headers alone, against GDCM's own series helper
// (what ITK's GDCMSeriesFileNames, with series details, used: it reads every file whole).

#include "skelnav/io/dicom_series_listing.hpp"

#include <gdcmImageWriter.h>
#include <gdcmSerieHelper.h>
#include <gdcmTrace.h>
#include <gdcmUIDGenerator.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dicom_elements.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;
using detail::list_dicom_series;
using detail::ListedDicomSeries;

using testing::insert_text;

struct Slice {
  std::string series_uid;
  int series_number = 1;
  double z_mm = 0;      // ImagePositionPatient's third value
  int instance = 1;     // InstanceNumber
  unsigned rows = 4;
};

// A 5 x rows CT slice of int16.
void write_slice(const fs::path& path, const Slice& s) {
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  image.SetNumberOfDimensions(3);  // (a 2-D image's origin loses its z)
  const unsigned dims[3] = {5, s.rows, 1};
  image.SetDimensions(dims);
  image.SetPixelFormat(gdcm::PixelFormat(gdcm::PixelFormat::INT16));
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const double origin_mm[3] = {-10, 20, s.z_mm};  // (the writer's ImagePositionPatient)
  image.SetOrigin(origin_mm);
  std::vector<int16_t> pixels(5 * s.rows, static_cast<int16_t>(s.instance));
  gdcm::DataElement pixel_data(gdcm::Tag(0x7fe0, 0x0010));
  pixel_data.SetByteValue(reinterpret_cast<const char*>(pixels.data()), static_cast<uint32_t>(pixels.size() * 2));
  image.SetDataElement(pixel_data);
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  gdcm::UIDGenerator uid;
  insert_text(ds, 0x0008, 0x0016, gdcm::VR::UI, gdcm::MediaStorage::GetMSString(gdcm::MediaStorage::CTImageStorage));
  insert_text(ds, 0x0008, 0x0018, gdcm::VR::UI, uid.Generate());
  insert_text(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
  insert_text(ds, 0x0020, 0x000e, gdcm::VR::UI, s.series_uid);
  insert_text(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(s.series_number));
  insert_text(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(s.instance));
  insert_text(ds, 0x0018, 0x0050, gdcm::VR::DS, "2.5");
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

// A DICOM data set with no image (no Rows, Columns or pixel data), as a structured report is.
void write_non_image(const fs::path& path, const std::string& series_uid) {
  gdcm::Writer writer;
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  gdcm::UIDGenerator uid;
  insert_text(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.88.11");
  insert_text(ds, 0x0008, 0x0018, gdcm::VR::UI, uid.Generate());
  insert_text(ds, 0x0008, 0x0060, gdcm::VR::CS, "SR");
  insert_text(ds, 0x0020, 0x000e, gdcm::VR::UI, series_uid);
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

fs::path slice_file(const fs::path& dir, char letter, int number) {
  char name[16];
  std::snprintf(name, sizeof name, "%c%d.dcm", letter, number);
  return dir / name;
}

std::vector<std::string> files_in(const fs::path& folder) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path().string());
  return files;
}

// GDCM's series helper on the folder: every series in its order, files ordered as it orders them.
std::vector<ListedDicomSeries> gdcm_series_helper(const fs::path& folder) {
  gdcm::SerieHelper helper;
  helper.SetUseSeriesDetails(true);
  helper.CreateDefaultUniqueSeriesIdentifier();
  helper.SetDirectory(folder.string());
  std::vector<ListedDicomSeries> listed;
  for (gdcm::FileList* list = helper.GetFirstSingleSerieUIDFileSet(); list; list = helper.GetNextSingleSerieUIDFileSet()) {
    if (list->empty()) continue;
    helper.OrderFileList(list);
    ListedDicomSeries s;
    s.gdcm_id = helper.CreateUniqueSeriesIdentifier((*list)[0]);
    for (const auto& file : *list) s.files.push_back(file->filename);
    listed.push_back(s);
  }
  return listed;
}

void expect_same_series(const std::vector<ListedDicomSeries>& ours, const std::vector<ListedDicomSeries>& truth) {
  ASSERT_EQ(ours.size(), truth.size());
  for (size_t s = 0; s < ours.size(); ++s) {
    SCOPED_TRACE(truth[s].gdcm_id);
    EXPECT_EQ(ours[s].gdcm_id, truth[s].gdcm_id);
    EXPECT_EQ(ours[s].files, truth[s].files);
  }
}

TEST(DicomSeriesListing, GroupsAndSortsAsGdcmsSeriesHelper) {
  gdcm::Trace::WarningOff();  // (GDCM's writer and series helper)
  const fs::path dir = testing::scratch_dir() / "mixed";
  fs::create_directories(dir);
  // A: five slices whose file names do not follow their positions (the order is by position).
  const int a_order[5] = {3, 0, 4, 1, 2};
  for (int f = 0; f < 5; ++f)
    write_slice(slice_file(dir, 'a', f), {"1.2.3.1", 7, 2.5 * a_order[f], f + 1});
  // B: the same UID with another SeriesNumber (a scout): a series of its own.
  for (int f = 0; f < 2; ++f) write_slice(slice_file(dir, 'b', f), {"1.2.3.1", 8, 10.0 * f, f + 1});
  // C: three slices at one position: ordered by InstanceNumber.
  const int c_instance[3] = {3, 1, 2};
  for (int f = 0; f < 3; ++f)
    write_slice(slice_file(dir, 'c', f), {"1.2.3.3", 1, 4.0, c_instance[f]});
  // D: two slices at one position with one InstanceNumber: ordered by file name.
  for (const char* name : {"d1.dcm", "d0.dcm"}) write_slice(dir / name, {"1.2.3.4", 1, 0.0, 5});
  // E: another size of the same UID and number as A.
  write_slice(dir / "e0.dcm", {"1.2.3.1", 7, 0.0, 9, 6});
  // Not slices: a DICOM without an image, a text file.
  write_non_image(dir / "report.dcm", "1.2.3.9");
  std::ofstream(dir / "notes.txt") << "not DICOM\n";

  const std::vector<ListedDicomSeries> truth = gdcm_series_helper(dir);
  ASSERT_EQ(truth.size(), 5u);
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    const std::vector<ListedDicomSeries> ours = list_dicom_series(files_in(dir), threads);
    expect_same_series(ours, truth);
    ASSERT_EQ(ours.size(), 5u);
    EXPECT_EQ(ours[0].gdcm_id, "1.2.3.1.72.545");  // UID, then number 7, thickness 2.5, rows 4, columns 5
    EXPECT_EQ(ours[0].uid, "1.2.3.1");
    EXPECT_EQ(ours[0].modality, "CT");
    EXPECT_EQ(ours[0].files.front(), (dir / "a1.dcm").string());  // z = 0
    EXPECT_EQ(ours[0].files.back(), (dir / "a2.dcm").string());   // z = 10
  }
}

TEST(DicomSeriesListing, ChestCtIsListedAsGdcmsSeriesHelperListsIt) {
  constexpr const char* kChest = "lidc-idri-0314-chest-ct/dicom";
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const fs::path folder = testing::shared_data(kChest);
  const std::vector<ListedDicomSeries> ours = list_dicom_series(files_in(folder), 2);
  expect_same_series(ours, gdcm_series_helper(folder));
  ASSERT_EQ(ours.size(), 1u);
  EXPECT_EQ(ours[0].files.size(), 275u);
}

}  // namespace
}  // namespace skelnav
