#pragma once
// Test helper for the DICOM tests that write small files with GDCM: one text element set in a
// data set (padded to an even length as DICOM wants: UI with NUL, other VRs with a space).

#include <gdcmDataElement.h>
#include <gdcmDataSet.h>

#include <cstdint>
#include <string>

namespace skelnav::testing {

inline void insert_text(gdcm::DataSet& ds, uint16_t group, uint16_t element, gdcm::VR vr, std::string value) {
  if (value.size() % 2 == 1) value += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(vr);
  de.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(de);
}

}  // namespace skelnav::testing
