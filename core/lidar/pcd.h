#pragma once
// Point Cloud Data files (PCL's .pcd, version 0.7 and the older 0.5/0.6 headers), read and
// written without PCL:
//
//   # .PCD v0.7 - Point Cloud Data file format      (comment lines start with '#')
//   VERSION 0.7
//   FIELDS x y z intensity ring timestamp
//   SIZE 4 4 4 4 2 8
//   TYPE F F F F U F                                  (F float, I signed, U unsigned)
//   COUNT 1 1 1 1 1 1                                 (optional, default 1)
//   WIDTH 80787
//   HEIGHT 1
//   VIEWPOINT 0 0 0 1 0 0 0                           (optional)
//   POINTS 80787                                      (optional, default WIDTH x HEIGHT)
//   DATA binary_compressed                            (ascii | binary | binary_compressed)
//
// ascii: one point per line, COUNT values per field. binary: the records packed, fields in
// order, little-endian. binary_compressed: uint32 compressed size, uint32 uncompressed size,
// then that many bytes of LZF (liblzf's format) that decompress to the fields one after the
// other (all points' x, then all y, ...). Fields named "_" are padding.
//
// Errors name the file, the byte offset and the problem (unknown header key, inconsistent
// sizes, truncated data, corrupt LZF).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/lidar/point_fields.h"

namespace boresight {

enum class PcdData { kAscii, kBinary, kBinaryCompressed };
std::string ToString(PcdData data);  // "ascii", "binary", "binary_compressed"
bool ParsePcdData(const std::string& text, PcdData* data);  // false for other text

struct PcdHeader {
  std::string version = "0.7";
  std::vector<PointField> fields;  // offsets within a packed record
  std::uint32_t point_step = 0;    // bytes of a packed record
  std::uint64_t width = 0;
  std::uint64_t height = 1;
  std::uint64_t points = 0;
  PcdData data = PcdData::kBinary;
  std::uint64_t data_offset = 0;  // bytes from the file's start to the data
};

// One cloud's data, field by field: element e of field f of point i is at
//   bytes[field_start[f] + i * field_stride[f] + e * ScalarSize(type)].
struct PcdCloud {
  PcdHeader header;
  std::vector<std::uint8_t> bytes;
  std::vector<std::size_t> field_start;
  std::vector<std::size_t> field_stride;

  double Value(std::size_t point, int field, int element = 0) const {
    const PointField& f = header.fields[static_cast<std::size_t>(field)];
    return ReadScalar(bytes.data() + field_start[static_cast<std::size_t>(field)] +
                          point * field_stride[static_cast<std::size_t>(field)] +
                          static_cast<std::size_t>(element) * ScalarSize(f.type),
                      f.type);
  }
};

// Parses the header at the start of `text` (the whole file or at least its header). Throws
// Error naming `path`.
PcdHeader ParsePcdHeader(const std::string& path, const std::string& text);
// Reads one PCD file. Throws Error.
PcdCloud ReadPcd(const std::string& path);
// The same from the file's bytes (`path` only names it in messages).
PcdCloud ParsePcd(const std::string& path, const std::string& file_bytes);

// LZF (liblzf's format, as PCL uses it). Decompress: false and *problem for corrupt input or
// an output that is not exactly out_size bytes. Compress: a valid LZF stream of `in`.
bool LzfDecompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                   std::size_t out_size, std::string* problem);
std::vector<std::uint8_t> LzfCompress(const std::uint8_t* in, std::size_t in_size);

// Writes a cloud: `fields` (offsets are recomputed, packed in order) and `records` packed
// records (point_step bytes each, the fields' order). Throws Error.
void WritePcd(const std::string& path, std::vector<PointField> fields,
              const std::vector<std::uint8_t>& records, std::uint64_t points, PcdData data);

}  // namespace boresight
