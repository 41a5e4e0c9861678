// The stored voxel types (voxel_stream.hpp): their sizes and names, and their conversion to
// float (with a rescale) and to exact int64 labels.

#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

uint64_t stored_type_bytes(StoredType type) {
  switch (type) {
    case StoredType::kUint8: case StoredType::kInt8: return 1;
    case StoredType::kUint16: case StoredType::kInt16: return 2;
    case StoredType::kUint32: case StoredType::kInt32: case StoredType::kFloat32: return 4;
    default: return 8;
  }
}

const char* stored_type_name(StoredType type) {
  switch (type) {
    case StoredType::kUint8: return "uint8";
    case StoredType::kInt8: return "int8";
    case StoredType::kUint16: return "uint16";
    case StoredType::kInt16: return "int16";
    case StoredType::kUint32: return "uint32";
    case StoredType::kInt32: return "int32";
    case StoredType::kUint64: return "uint64";
    case StoredType::kInt64: return "int64";
    case StoredType::kFloat32: return "float32";
    default: return "float64";
  }
}

bool stored_type_is_integer(StoredType type) { return type != StoredType::kFloat32 && type != StoredType::kFloat64; }

namespace {

template <class S, class T>
void convert_values(const unsigned char* src, T* dst, uint64_t n, double slope, double intercept) {
  const bool plain = slope == 1 && intercept == 0;
  for (uint64_t i = 0; i < n; ++i) {
    S v;
    std::memcpy(&v, src + i * sizeof(S), sizeof(S));
    if constexpr (std::is_floating_point_v<T>) {
      dst[i] = plain ? static_cast<T>(v) : static_cast<T>(static_cast<double>(v) * slope + intercept);
    } else {
      dst[i] = static_cast<T>(v);
    }
  }
}

template <class T>
void dispatch(StoredType type, const unsigned char* src, T* dst, uint64_t n, double slope, double intercept) {
  switch (type) {
    case StoredType::kUint8: return convert_values<uint8_t>(src, dst, n, slope, intercept);
    case StoredType::kInt8: return convert_values<int8_t>(src, dst, n, slope, intercept);
    case StoredType::kUint16: return convert_values<uint16_t>(src, dst, n, slope, intercept);
    case StoredType::kInt16: return convert_values<int16_t>(src, dst, n, slope, intercept);
    case StoredType::kUint32: return convert_values<uint32_t>(src, dst, n, slope, intercept);
    case StoredType::kInt32: return convert_values<int32_t>(src, dst, n, slope, intercept);
    case StoredType::kUint64: return convert_values<uint64_t>(src, dst, n, slope, intercept);
    case StoredType::kInt64: return convert_values<int64_t>(src, dst, n, slope, intercept);
    case StoredType::kFloat32: return convert_values<float>(src, dst, n, slope, intercept);
    case StoredType::kFloat64: return convert_values<double>(src, dst, n, slope, intercept);
  }
}

}  // namespace

void convert_stored(StoredType type, const unsigned char* src, float* dst, uint64_t n, double slope, double intercept) {
  dispatch(type, src, dst, n, slope, intercept);
}

void convert_stored(StoredType type, const unsigned char* src, int64_t* dst, uint64_t n, const std::string& what) {
  if (!stored_type_is_integer(type))
    throw InputError(what + " stores " + stored_type_name(type) +
                     " values, not integer labels; read it as a scan, or save the labels as integers");
  if (type == StoredType::kUint64)
    for (uint64_t i = 0; i < n; ++i) {
      uint64_t v;
      std::memcpy(&v, src + i * 8, 8);
      if (v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
        throw InputError("cannot read " + what + " as labels: it holds the value " + std::to_string(v) +
                         ", beyond 2^63 - 1; renumber its labels");
    }
  dispatch(type, src, dst, n, 1, 0);
}

}  // namespace skelnav
