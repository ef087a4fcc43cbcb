#pragma once
// NumPy .npy files (format version 1.0, C order, little endian), so that datasets and test
// vectors are read by Python with numpy alone. Writers fill a file of known shape record by
// record at fixed offsets (positional writes, safe from several threads and independent of
// their order), into a temporary file that commit() syncs and renames into place.
#include <cstdint>
#include <string>
#include <vector>

namespace laxray {

// dtype strings as numpy spells them: "|u1", "<u2", "<f4"
struct NpyArray {
  std::string dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;  // raw little-endian data, C order
  int64_t count() const;
};

// the header (magic, version, dict, padding to a multiple of 64 bytes)
std::string npy_header(const std::string& dtype, const std::vector<int64_t>& shape);

// Throws laxray::Error naming the file for a missing file, a bad magic or header, an
// unsupported dtype or order, or a data size that does not match the shape.
NpyArray read_npy(const std::string& path);
// the same from a file's bytes held in memory; errors name `source`
NpyArray read_npy_bytes(const std::string& bytes, const std::string& source);
void write_npy_atomic(const std::string& path, const std::string& dtype,
                      const std::vector<int64_t>& shape, const void* data, size_t bytes);

// shape[0] records of prod(shape[1:]) elements each
class NpyRecordWriter {
 public:
  NpyRecordWriter(const std::string& path, const std::string& dtype,
                  const std::vector<int64_t>& shape);
  ~NpyRecordWriter();  // an uncommitted file is removed
  NpyRecordWriter(const NpyRecordWriter&) = delete;
  NpyRecordWriter& operator=(const NpyRecordWriter&) = delete;
  size_t record_bytes() const { return record_bytes_; }
  void write(int64_t index, const void* record);  // exactly record_bytes()
  void commit();  // fsync, rename over the final path, fsync the folder

 private:
  std::string path_, tmp_;
  int fd_ = -1;
  size_t header_bytes_ = 0, record_bytes_ = 0;
  int64_t records_ = 0;
};

}  // namespace laxray
