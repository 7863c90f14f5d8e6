#include "core/lidar/pcd.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// A decompressed cloud larger than this is not a sweep (and a corrupt size must not make us
// allocate it).
constexpr std::uint64_t kMaxCloudBytes = 1ull << 31;

[[noreturn]] void Fail(const std::string& path, std::uint64_t offset, const std::string& problem) {
  throw Error(FileErrorMessage(path, offset, problem));
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string word;
  while (in >> word) words.push_back(word);
  return words;
}

bool ParseUnsigned(const std::string& text, std::uint64_t* value) {
  if (text.empty() || text[0] == '-' || text[0] == '+') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size()) return false;
  *value = v;
  return true;
}

bool TypeFrom(char type, std::uint64_t size, ScalarType* out) {
  switch (type) {
    case 'F':
      if (size == 4)
        *out = ScalarType::kFloat32;
      else if (size == 8)
        *out = ScalarType::kFloat64;
      else
        return false;
      return true;
    case 'I':
      if (size == 1)
        *out = ScalarType::kInt8;
      else if (size == 2)
        *out = ScalarType::kInt16;
      else if (size == 4)
        *out = ScalarType::kInt32;
      else if (size == 8)
        *out = ScalarType::kInt64;
      else
        return false;
      return true;
    case 'U':
      if (size == 1)
        *out = ScalarType::kUint8;
      else if (size == 2)
        *out = ScalarType::kUint16;
      else if (size == 4)
        *out = ScalarType::kUint32;
      else if (size == 8)
        *out = ScalarType::kUint64;
      else
        return false;
      return true;
    default:
      return false;
  }
}

char TypeLetter(ScalarType type) {
  if (IsFloating(type)) return 'F';
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kInt16:
    case ScalarType::kInt32:
    case ScalarType::kInt64:
      return 'I';
    default:
      return 'U';
  }
}

}  // namespace

std::string ToString(PcdData data) {
  switch (data) {
    case PcdData::kAscii:
      return "ascii";
    case PcdData::kBinary:
      return "binary";
    case PcdData::kBinaryCompressed:
      return "binary_compressed";
  }
  return "?";
}

bool ParsePcdData(const std::string& text, PcdData* data) {
  if (text == "ascii")
    *data = PcdData::kAscii;
  else if (text == "binary")
    *data = PcdData::kBinary;
  else if (text == "binary_compressed")
    *data = PcdData::kBinaryCompressed;
  else
    return false;
  return true;
}

PcdHeader ParsePcdHeader(const std::string& path, const std::string& text) {
  PcdHeader header;
  std::vector<std::string> names, sizes, types, counts;
  bool have_width = false, have_points = false, have_data = false;
  std::uint64_t pos = 0;
  int lines = 0;
  while (!have_data) {
    if (pos >= text.size()) {
      Fail(path, pos, lines == 0 ? "empty file, not a PCD file" : "PCD header without a DATA line");
    }
    std::size_t end = text.find('\n', pos);
    const bool last = end == std::string::npos;
    if (last) end = text.size();
    const std::uint64_t line_offset = pos;
    std::string line = text.substr(pos, end - pos);
    pos = last ? end : end + 1;
    ++lines;
    if (lines > 1000) Fail(path, line_offset, "PCD header longer than 1000 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> words = Split(line);
    if (words.empty()) continue;
    const std::string key = words[0];
    words.erase(words.begin());
    auto one_number = [&](std::uint64_t* value) {
      if (words.size() != 1 || !ParseUnsigned(words[0], value)) {
        Fail(path, line_offset, "PCD header " + key + " must be one non-negative integer");
      }
    };
    if (key == "VERSION") {
      header.version = words.empty() ? "" : words[0];
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = words;
    } else if (key == "SIZE") {
      sizes = words;
    } else if (key == "TYPE") {
      types = words;
    } else if (key == "COUNT") {
      counts = words;
    } else if (key == "WIDTH") {
      one_number(&header.width);
      have_width = true;
    } else if (key == "HEIGHT") {
      one_number(&header.height);
    } else if (key == "POINTS") {
      one_number(&header.points);
      have_points = true;
    } else if (key == "VIEWPOINT") {
      // The sensor's pose in the cloud's frame; sweeps are in the sensor frame.
    } else if (key == "DATA") {
      if (words.size() != 1 || !ParsePcdData(words[0], &header.data)) {
        Fail(path, line_offset,
             "PCD DATA must be ascii, binary or binary_compressed, got '" + line.substr(4) + "'");
      }
      have_data = true;
      header.data_offset = pos;
    } else {
      Fail(path, line_offset,
           lines == 1 ? "not a PCD file (it starts with '" + line.substr(0, 40) + "')"
                      : "unknown PCD header line '" + key + "'");
    }
  }
  if (names.empty()) Fail(path, 0, "PCD header has no FIELDS");
  if (sizes.size() != names.size() || types.size() != names.size() ||
      (!counts.empty() && counts.size() != names.size())) {
    Fail(path, 0,
         "PCD header FIELDS (" + std::to_string(names.size()) + "), SIZE (" +
             std::to_string(sizes.size()) + "), TYPE (" + std::to_string(types.size()) +
             ") and COUNT (" + std::to_string(counts.size()) + ") disagree in length");
  }
  if (!have_width) Fail(path, 0, "PCD header has no WIDTH");
  if (header.width > kMaxCloudBytes ||
      (header.height > 0 && header.width > kMaxCloudBytes / header.height)) {
    Fail(path, 0, "PCD WIDTH x HEIGHT is implausibly large");
  }
  if (!have_points) header.points = header.width * header.height;
  if (header.points != header.width * header.height) {
    Fail(path, 0,
         "PCD POINTS " + std::to_string(header.points) +
             " is not WIDTH x HEIGHT = " + std::to_string(header.width * header.height));
  }
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::uint64_t size = 0, count = 1;
    ScalarType type;
    if (!ParseUnsigned(sizes[i], &size) || types[i].size() != 1 ||
        !TypeFrom(types[i][0], size, &type)) {
      Fail(path, 0,
           "PCD field '" + names[i] + "': TYPE " + types[i] + " with SIZE " + sizes[i] +
               " is not a known scalar type");
    }
    if (!counts.empty() && (!ParseUnsigned(counts[i], &count) || count == 0 || count > 4096)) {
      Fail(path, 0, "PCD field '" + names[i] + "': COUNT " + counts[i] + " is not 1..4096");
    }
    PointField field;
    field.name = names[i];
    field.type = type;
    field.offset = static_cast<std::uint32_t>(offset);
    field.count = static_cast<std::uint32_t>(count);
    header.fields.push_back(field);
    offset += size * count;
  }
  if (offset > 65536) Fail(path, 0, "PCD record of " + std::to_string(offset) + " bytes");
  header.point_step = static_cast<std::uint32_t>(offset);
  if (header.points * header.point_step > kMaxCloudBytes) {
    Fail(path, 0,
         "PCD cloud of " + std::to_string(header.points) + " points x " +
             std::to_string(header.point_step) + " bytes is too large for one sweep");
  }
  return header;
}

PcdCloud ReadPcd(const std::string& path) { return ParsePcd(path, ReadWholeFile(path)); }

PcdCloud ParsePcd(const std::string& path, const std::string& file) {
  PcdCloud cloud;
  cloud.header = ParsePcdHeader(path, file);
  const PcdHeader& h = cloud.header;
  const std::size_t n = static_cast<std::size_t>(h.points);
  const std::size_t step = h.point_step;
  const std::size_t total = n * step;
  const std::size_t fields = h.fields.size();
  cloud.field_start.resize(fields);
  cloud.field_stride.resize(fields);
  const auto* data = reinterpret_cast<const std::uint8_t*>(file.data()) + h.data_offset;
  const std::uint64_t available = file.size() - h.data_offset;
  if (h.data == PcdData::kBinaryCompressed) {
    if (available < 8) {
      Fail(path, h.data_offset, "binary_compressed data is truncated (no size words)");
    }
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, data, 4);
    std::memcpy(&uncompressed, data + 4, 4);
    if (uncompressed != total) {
      Fail(path, h.data_offset + 4,
           "binary_compressed: uncompressed size " + std::to_string(uncompressed) +
               " bytes is not POINTS x record = " + std::to_string(total) + " bytes");
    }
    // LZF expands at most 88-fold (3 bytes for a 264-byte back reference).
    if (static_cast<std::uint64_t>(uncompressed) > 88ull * compressed + 64) {
      Fail(path, h.data_offset,
           "binary_compressed: " + std::to_string(compressed) + " compressed bytes cannot hold " +
               std::to_string(uncompressed) + " bytes");
    }
    if (compressed > available - 8) {
      Fail(path, h.data_offset,
           "binary_compressed data is truncated: " + std::to_string(compressed) +
               " compressed bytes announced, " + std::to_string(available - 8) + " in the file");
    }
    cloud.bytes.resize(total);
    std::string problem;
    if (total > 0 && !LzfDecompress(data + 8, compressed, cloud.bytes.data(), total, &problem)) {
      Fail(path, h.data_offset + 8, "binary_compressed data is corrupt: " + problem);
    }
    for (std::size_t f = 0; f < fields; ++f) {
      cloud.field_start[f] = n * h.fields[f].offset;
      cloud.field_stride[f] =
          static_cast<std::size_t>(ScalarSize(h.fields[f].type)) * h.fields[f].count;
    }
    return cloud;
  }
  for (std::size_t f = 0; f < fields; ++f) {
    cloud.field_start[f] = h.fields[f].offset;
    cloud.field_stride[f] = step;
  }
  if (h.data == PcdData::kBinary) {
    if (available < total) {
      Fail(path, h.data_offset + available,
           "binary data is truncated: " + std::to_string(n) + " points need " +
               std::to_string(total) + " bytes, the file holds " + std::to_string(available));
    }
    cloud.bytes.assign(data, data + total);
    return cloud;
  }
  // ascii: parse into packed records (each value takes at least two characters).
  std::uint64_t values_per_point = 0;
  for (const PointField& f : h.fields) values_per_point += f.count;
  if (available < 2 * values_per_point * n - (n > 0 ? 1 : 0)) {
    Fail(path, h.data_offset + available,
         "ascii data is truncated: " + std::to_string(n) + " points cannot fit in " +
             std::to_string(available) + " bytes");
  }
  cloud.bytes.assign(total, 0);
  const char* p = file.data() + h.data_offset;
  const char* const end = file.data() + file.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t f = 0; f < fields; ++f) {
      const PointField& field = h.fields[f];
      for (std::uint32_t e = 0; e < field.count; ++e) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
        const std::uint64_t at = static_cast<std::uint64_t>(p - file.data());
        if (p >= end) {
          Fail(path, at,
               "ascii data is truncated: point " + std::to_string(i) + " of " + std::to_string(n) +
                   " is missing");
        }
        const char* token_end = p;
        while (token_end < end && !(*token_end == ' ' || *token_end == '\t' || *token_end == '\r' ||
                                    *token_end == '\n')) {
          ++token_end;
        }
        const std::string token(p, token_end);
        char* parsed_end = nullptr;
        const double value = std::strtod(token.c_str(), &parsed_end);
        if (token.size() > 64 || parsed_end != token.c_str() + token.size()) {
          Fail(path, at,
               "ascii data: '" + token.substr(0, 64) + "' is not a number (field '" + field.name +
                   "', point " + std::to_string(i) + ")");
        }
        if (!FitsScalar(value, field.type)) {
          Fail(path, at,
               "ascii data: " + token.substr(0, 64) + " does not fit field '" + field.name + "' (" +
                   ToString(field.type) + ", point " + std::to_string(i) + ")");
        }
        WriteScalar(value, field.type,
                    cloud.bytes.data() + i * step + field.offset +
                        static_cast<std::size_t>(e) * ScalarSize(field.type));
        p = token_end;
      }
    }
  }
  return cloud;
}

bool LzfDecompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                   std::size_t out_size, std::string* problem) {
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t length = ctrl + 1;
      if (ip + length > in_size) {
        *problem = "literal run past the end of the input at input byte " + std::to_string(ip);
        return false;
      }
      if (op + length > out_size) {
        *problem = "output longer than the announced " + std::to_string(out_size) + " bytes";
        return false;
      }
      std::memcpy(out + op, in + ip, length);
      ip += length;
      op += length;
      continue;
    }
    std::size_t length = ctrl >> 5;
    std::size_t distance = (ctrl & 0x1fu) << 8;
    if (length == 7) {
      if (ip >= in_size) {
        *problem = "back reference cut off at input byte " + std::to_string(ip);
        return false;
      }
      length += in[ip++];
    }
    if (ip >= in_size) {
      *problem = "back reference cut off at input byte " + std::to_string(ip);
      return false;
    }
    distance += in[ip++];
    length += 2;
    if (distance + 1 > op) {
      *problem =
          "back reference before the start of the output at input byte " + std::to_string(ip);
      return false;
    }
    if (op + length > out_size) {
      *problem = "output longer than the announced " + std::to_string(out_size) + " bytes";
      return false;
    }
    const std::size_t from = op - distance - 1;
    if (distance + 1 >= length) {
      std::memcpy(out + op, out + from, length);
    } else {
      for (std::size_t k = 0; k < length; ++k) out[op + k] = out[from + k];  // overlaps: repeats
    }
    op += length;
  }
  if (op != out_size) {
    *problem = "decompressed to " + std::to_string(op) + " bytes, " + std::to_string(out_size) +
               " announced";
    return false;
  }
  return true;
}

std::vector<std::uint8_t> LzfCompress(const std::uint8_t* in, std::size_t in_size) {
  constexpr int kHashBits = 16;
  constexpr std::size_t kMaxDistance = 1u << 13;  // 8192
  constexpr std::size_t kMaxLength = 264;         // 2 + 7 + 255
  std::vector<std::uint8_t> out;
  out.reserve(in_size + in_size / 32 + 16);
  std::vector<std::size_t> table(std::size_t{1} << kHashBits,
                                 std::numeric_limits<std::size_t>::max());
  std::size_t literal_start = 0;  // first byte of the pending literal run
  auto flush_literals = [&](std::size_t up_to) {
    while (literal_start < up_to) {
      const std::size_t length = std::min<std::size_t>(32, up_to - literal_start);
      out.push_back(static_cast<std::uint8_t>(length - 1));
      out.insert(out.end(), in + literal_start, in + literal_start + length);
      literal_start += length;
    }
  };
  std::size_t ip = 0;
  while (ip + 2 < in_size) {
    const std::uint32_t key =
        (std::uint32_t{in[ip]} << 16) | (std::uint32_t{in[ip + 1]} << 8) | in[ip + 2];
    const std::size_t h = ((key * 2654435761u) >> (32 - kHashBits)) & ((1u << kHashBits) - 1);
    const std::size_t ref = table[h];
    table[h] = ip;
    if (ref < ip && ip - ref - 1 < kMaxDistance && in[ref] == in[ip] && in[ref + 1] == in[ip + 1] &&
        in[ref + 2] == in[ip + 2]) {
      std::size_t length = 3;
      const std::size_t max_length = std::min(kMaxLength, in_size - ip);
      while (length < max_length && in[ref + length] == in[ip + length]) ++length;
      flush_literals(ip);
      const std::size_t distance = ip - ref - 1;
      const std::size_t code = length - 2;
      if (code < 7) {
        out.push_back(static_cast<std::uint8_t>((code << 5) | (distance >> 8)));
      } else {
        out.push_back(static_cast<std::uint8_t>((7u << 5) | (distance >> 8)));
        out.push_back(static_cast<std::uint8_t>(code - 7));
      }
      out.push_back(static_cast<std::uint8_t>(distance & 0xff));
      ip += length;
      literal_start = ip;
    } else {
      ++ip;
    }
  }
  flush_literals(in_size);
  return out;
}

void WritePcd(const std::string& path, std::vector<PointField> fields,
              const std::vector<std::uint8_t>& records, std::uint64_t points, PcdData data) {
  std::uint32_t step = 0;
  for (PointField& f : fields) {
    f.offset = step;
    step += static_cast<std::uint32_t>(ScalarSize(f.type)) * f.count;
  }
  if (records.size() != points * step) {
    throw Error(FileErrorMessage(path, "PCD writer: records do not match the fields"));
  }
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const PointField& f : fields) header << ' ' << f.name;
  header << "\nSIZE";
  for (const PointField& f : fields) header << ' ' << ScalarSize(f.type);
  header << "\nTYPE";
  for (const PointField& f : fields) header << ' ' << TypeLetter(f.type);
  header << "\nCOUNT";
  for (const PointField& f : fields) header << ' ' << f.count;
  header << "\nWIDTH " << points << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points
         << "\nDATA " << ToString(data) << "\n";
  std::string body = header.str();
  if (data == PcdData::kBinary) {
    body.append(reinterpret_cast<const char*>(records.data()), records.size());
  } else if (data == PcdData::kBinaryCompressed) {
    std::vector<std::uint8_t> columns(records.size());
    std::size_t at = 0;
    for (const PointField& f : fields) {
      const std::size_t size = static_cast<std::size_t>(ScalarSize(f.type)) * f.count;
      for (std::uint64_t i = 0; i < points; ++i) {
        std::memcpy(columns.data() + at, records.data() + i * step + f.offset, size);
        at += size;
      }
    }
    const std::vector<std::uint8_t> compressed = LzfCompress(columns.data(), columns.size());
    const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(compressed.size()),
                                    static_cast<std::uint32_t>(columns.size())};
    body.append(reinterpret_cast<const char*>(sizes), sizeof(sizes));
    body.append(reinterpret_cast<const char*>(compressed.data()), compressed.size());
  } else {
    char number[40];
    for (std::uint64_t i = 0; i < points; ++i) {
      for (std::size_t k = 0; k < fields.size(); ++k) {
        const PointField& f = fields[k];
        for (std::uint32_t e = 0; e < f.count; ++e) {
          const double v = ReadScalar(records.data() + i * step + f.offset +
                                          static_cast<std::size_t>(e) * ScalarSize(f.type),
                                      f.type);
          std::snprintf(number, sizeof(number), f.type == ScalarType::kFloat32 ? "%.9g" : "%.17g",
                        v);
          if (k > 0 || e > 0) body += ' ';
          body += number;
        }
      }
      body += '\n';
    }
  }
  WriteFileAtomically(path, body);
}

}  // namespace boresight
