#pragma once
// Where a MetaImage's voxels lie (.mha with its data after the header, or .mhd naming its data
// file), for read_payload: its header's ElementDataFile (LOCAL: after the header's last line),
// HeaderSize (bytes to skip; -1: the data are the file's end), CompressedData (zlib),
// ElementByteOrderMSB, and the type and sizes MetaIO reads.
// Throws InputError (what to do) for an element type skelnav does not read, HeaderSize -1 with
// compressed data, no ElementDataFile, or data split over several files; itk::ExceptionObject
// when MetaIO cannot read the header at all (the caller words it).

#include <filesystem>

#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

PayloadSource metaimage_payload_source(const std::filesystem::path& path);

}  // namespace skelnav
