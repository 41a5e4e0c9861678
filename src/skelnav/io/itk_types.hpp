#pragma once
// ITK's pixel component types as ours (io/ internal: ITK stays inside io/).

#include <itkImageIOBase.h>

#include <optional>
#include <string>

#include "skelnav/io/voxel_stream.hpp"

namespace skelnav::detail {

/// The stored type of an ITK component type; nullopt for types skelnav does not read.
inline std::optional<StoredType> stored_type_of(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return StoredType::kUint8;
    case C::CHAR: return StoredType::kInt8;
    case C::USHORT: return StoredType::kUint16;
    case C::SHORT: return StoredType::kInt16;
    case C::UINT: return StoredType::kUint32;
    case C::INT: return StoredType::kInt32;
    case C::ULONG: case C::ULONGLONG: return StoredType::kUint64;  // 64 bits on Linux
    case C::LONG: case C::LONGLONG: return StoredType::kInt64;
    case C::FLOAT: return StoredType::kFloat32;
    case C::DOUBLE: return StoredType::kFloat64;
    default: return std::nullopt;
  }
}

/// "uint8", "int16", "float64"... (ITK's own name for anything else).
inline std::string component_name(itk::IOComponentEnum c) {
  const std::optional<StoredType> t = stored_type_of(c);
  return t ? stored_type_name(*t) : itk::ImageIOBase::GetComponentTypeAsString(c);
}

}  // namespace skelnav::detail
