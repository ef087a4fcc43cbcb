#include "laxray/io/npy.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"

namespace laxray {

namespace {

size_t dtype_size(const std::string& dtype, const std::string& where) {
  if (dtype == "|u1" || dtype == "|b1" || dtype == "|i1") return 1;
  if (dtype == "<u2" || dtype == "<i2" || dtype == "<f2") return 2;
  if (dtype == "<u4" || dtype == "<i4" || dtype == "<f4") return 4;
  if (dtype == "<u8" || dtype == "<i8" || dtype == "<f8") return 8;
  throw Error(where + ": unsupported npy dtype '" + dtype + "'");
}

int64_t product(const std::vector<int64_t>& shape, size_t from) {
  int64_t n = 1;
  for (size_t i = from; i < shape.size(); ++i) n *= shape[i];
  return n;
}

// the value of `key` in numpy's header dict, e.g. 'descr': '<f4' -> <f4
std::string dict_value(const std::string& header, const std::string& key,
                       const std::string& where) {
  const size_t k = header.find("'" + key + "'");
  if (k == std::string::npos) throw Error(where + ": npy header has no '" + key + "'");
  size_t v = header.find(':', k);
  if (v == std::string::npos) throw Error(where + ": malformed npy header");
  ++v;
  while (v < header.size() && header[v] == ' ') ++v;
  if (v >= header.size()) throw Error(where + ": malformed npy header");
  char close = 0;
  if (header[v] == '\'') close = '\'';
  if (header[v] == '(') close = ')';
  if (close) {
    const size_t e = header.find(close, v + 1);
    if (e == std::string::npos) throw Error(where + ": malformed npy header");
    return header.substr(v + 1, e - v - 1);
  }
  const size_t e = header.find_first_of(",}", v);
  return header.substr(v, e == std::string::npos ? std::string::npos : e - v);
}

}  // namespace

int64_t NpyArray::count() const {
  return product(shape, 0);
}

std::string npy_header(const std::string& dtype, const std::vector<int64_t>& shape) {
  std::ostringstream dict;
  dict << "{'descr': '" << dtype << "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < shape.size(); ++i)
    dict << shape[i] << (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
  dict << "), }";
  std::string text = dict.str();
  // magic (6) + version (2) + length (2) + text + '\n', padded with spaces to 64 bytes
  const size_t unpadded = 10 + text.size() + 1;
  text.append((64 - unpadded % 64) % 64, ' ');
  text.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(text.size() & 0xff));
  out.push_back(static_cast<char>(text.size() >> 8));
  return out + text;
}

namespace {

// read_npy's parser over any stream (a file, or bytes in memory); errors name `path`
NpyArray read_npy_stream(std::istream& in, const std::string& path) {
  char pre[10];
  if (!in.read(pre, 10) || std::memcmp(pre, "\x93NUMPY", 6) != 0)
    throw Error(path + ": not an npy file (bad magic)");
  if (pre[6] != 1) throw Error(path + ": unsupported npy version " + std::to_string(int(pre[6])));
  const size_t header_len = static_cast<uint8_t>(pre[8]) | (static_cast<uint8_t>(pre[9]) << 8);
  std::string header(header_len, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_len)))
    throw Error(path + ": truncated npy header");
  NpyArray a;
  a.dtype = dict_value(header, "descr", path);
  if (dict_value(header, "fortran_order", path) != "False")
    throw Error(path + ": Fortran-order npy arrays are not supported");
  std::stringstream dims(dict_value(header, "shape", path));
  std::string item;
  while (std::getline(dims, item, ',')) {
    const size_t b = item.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    char* end = nullptr;
    const long long d = std::strtoll(item.c_str() + b, &end, 10);
    if (d < 0 || end == item.c_str() + b) throw Error(path + ": malformed npy shape");
    a.shape.push_back(d);
  }
  const size_t elem = dtype_size(a.dtype, path);
  // the element count without overflowing (a.count() would, for a crafted shape), and the data
  // checked against what the stream holds before anything is allocated
  const int64_t max_count = (int64_t(1) << 40) / static_cast<int64_t>(elem);
  int64_t count = 1;
  for (const int64_t d : a.shape) {
    if (d != 0 && count > max_count / d) throw Error(path + ": npy shape too large");
    count *= d;
  }
  const std::streampos data_at = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff available = in.tellg() - data_at;
  in.seekg(data_at);
  if (!in || available < static_cast<std::streamoff>(count * static_cast<int64_t>(elem)))
    throw Error(path + ": npy data shorter than its shape");
  a.bytes.resize(static_cast<size_t>(count) * elem);
  if (!in.read(reinterpret_cast<char*>(a.bytes.data()),
               static_cast<std::streamsize>(a.bytes.size())))
    throw Error(path + ": npy data shorter than its shape");
  return a;
}

}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open npy file");
  return read_npy_stream(in, path);
}

NpyArray read_npy_bytes(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes);
  return read_npy_stream(in, source);
}

void write_npy_atomic(const std::string& path, const std::string& dtype,
                      const std::vector<int64_t>& shape, const void* data, size_t bytes) {
  if (bytes != static_cast<size_t>(product(shape, 0)) * dtype_size(dtype, path))
    throw Error(path + ": npy data size does not match its shape");
  std::string out = npy_header(dtype, shape);
  out.append(static_cast<const char*>(data), bytes);
  write_file_atomic(path, out);
}

NpyRecordWriter::NpyRecordWriter(const std::string& path, const std::string& dtype,
                                 const std::vector<int64_t>& shape)
    : path_(path), tmp_(path + ".tmp"), records_(shape.empty() ? 0 : shape[0]) {
  if (shape.empty()) throw Error(path + ": an npy record file needs at least one dimension");
  record_bytes_ = static_cast<size_t>(product(shape, 1)) * dtype_size(dtype, path);
  const std::string header = npy_header(dtype, shape);
  header_bytes_ = header.size();
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0) throw Error(path + ": cannot create file");
  const off_t total =
      static_cast<off_t>(header_bytes_ + record_bytes_ * static_cast<size_t>(records_));
  if (::ftruncate(fd_, total) != 0 ||
      ::pwrite(fd_, header.data(), header.size(), 0) != static_cast<ssize_t>(header.size())) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
    throw Error(path + ": cannot write (disk full?)");
  }
}

NpyRecordWriter::~NpyRecordWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void NpyRecordWriter::write(int64_t index, const void* record) {
  if (index < 0 || index >= records_) throw Error(path_ + ": record index out of range");
  const off_t at = static_cast<off_t>(header_bytes_ + record_bytes_ * static_cast<size_t>(index));
  const char* p = static_cast<const char*>(record);
  size_t left = record_bytes_;
  while (left > 0) {
    const ssize_t n = ::pwrite(fd_, p, left, at + static_cast<off_t>(record_bytes_ - left));
    if (n <= 0) throw Error(path_ + ": cannot write (disk full?)");
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void NpyRecordWriter::commit() {
  if (fd_ < 0) throw Error(path_ + ": already committed");
  // synced before the rename and the folder after it, as write_file_atomic does
  const bool synced = ::fsync(fd_) == 0;
  const int rc = ::close(fd_);
  fd_ = -1;
  if (!synced || rc != 0 || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    ::unlink(tmp_.c_str());
    throw Error(path_ + ": cannot finish writing");
  }
  sync_parent_dir(path_);
}

}  // namespace laxray
