#pragma once
// OpenJPEG's own threads while a series' files decode in parallel (io/ internal).
//
// GDCM's JPEG 2000 codec asks OpenJPEG how many processors there are (opj_get_num_cpus) and
// decodes every file on that many OpenJPEG threads. While the files of a series already decode
// one per thread of ours, those threads only compete with ours for the same cores. So this
// module defines opj_get_num_cpus for the program (the dynamic linker gives GDCM the program's
// definition ahead of OpenJPEG's): 1 while an OpenJpegYieldsToFileThreads is alive, else the
// processors online, as OpenJPEG answers. Measured with `skelnav info` on the chest CT's JPEG
// 2000 copy (bench/dicom_decode.py, 5 rounds): 4.99 s, against 5.04-5.09 s without it (3 runs each, alternating).

namespace skelnav::detail {

/// While alive (and files decode on more than one thread), GDCM's JPEG 2000 codec runs OpenJPEG
/// on the calling thread. Any thread may create one; they nest.
class OpenJpegYieldsToFileThreads {
 public:
  explicit OpenJpegYieldsToFileThreads(bool files_in_parallel);
  ~OpenJpegYieldsToFileThreads();
  OpenJpegYieldsToFileThreads(const OpenJpegYieldsToFileThreads&) = delete;
  OpenJpegYieldsToFileThreads& operator=(const OpenJpegYieldsToFileThreads&) = delete;

 private:
  bool active_;
};

}  // namespace skelnav::detail
