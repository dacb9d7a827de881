// HDF5 wrapper over the HDF5 C++ API. HDF5 exceptions are caught here and become Status
// values; none leaves this file. Compressed float32 datasets can bypass HDF5's filter pipeline:
// the chunks are filtered here (the shuffle filter of H5Zshuffle.c, then zlib's compress2 as
// H5Zdeflate.c does) and written with H5Dwrite_chunk (HDF5 >= 1.10.3; Debian 12 has 1.10.8).
#include "formats/h5_file.h"

#include <H5Cpp.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <type_traits>
#include <utility>

#include "formats/file_io.h"

namespace mocapforge::formats {
namespace {

// Silences the HDF5 C library's own error printing; our messages replace it. Debian's HDF5 is
// built thread-safe, and there the printing setting belongs to each thread: once per thread,
// or a reader used on an OpenMP worker prints HDF5-DIAG stacks for a missing attribute.
void QuietHdf5() {
  static thread_local const bool once = [] {
    H5::Exception::dontPrint();
    return true;
  }();
  (void)once;
}

Status H5Error(ErrorKind kind, const std::string& path, const std::string& what,
               const H5::Exception& e) {
  std::string detail = e.getDetailMsg();
  return Status::Error(kind, path + ": " + what + (detail.empty() ? "" : ": " + detail));
}

// Runs fn, turning HDF5 exceptions into a Status.
Status Guard(ErrorKind kind, const std::string& path, const std::string& what,
             const std::function<Status()>& fn) {
  QuietHdf5();
  try {
    return fn();
  } catch (const H5::Exception& e) {
    return H5Error(kind, path, what, e);
  }
}

// The memory type of T and its file-side type. File-side types are fixed little-endian so
// files are the same on every machine.
template <typename T>
std::pair<const H5::PredType*, const H5::PredType*> TypesOf() {
  using H5::PredType;
  if constexpr (std::is_same_v<T, float>) return {&PredType::NATIVE_FLOAT, &PredType::IEEE_F32LE};
  else if constexpr (std::is_same_v<T, double>) return {&PredType::NATIVE_DOUBLE, &PredType::IEEE_F64LE};
  else if constexpr (std::is_same_v<T, std::int32_t>) return {&PredType::NATIVE_INT32, &PredType::STD_I32LE};
  else if constexpr (std::is_same_v<T, std::uint8_t>) return {&PredType::NATIVE_UINT8, &PredType::STD_U8LE};
  else if constexpr (std::is_same_v<T, std::uint16_t>) return {&PredType::NATIVE_UINT16, &PredType::STD_U16LE};
  else if constexpr (std::is_same_v<T, std::uint32_t>) return {&PredType::NATIVE_UINT32, &PredType::STD_U32LE};
  else static_assert(sizeof(T) == 0, "no HDF5 type for T");
}
template <typename T>
const H5::PredType& TypeOf() { return *TypesOf<T>().first; }
template <typename T>
const H5::PredType& FileTypeOf() { return *TypesOf<T>().second; }

// The root group for "" or "/", else the group or dataset named `object` (kept in *holder).
// (H5Object's destructor is protected, so the holder keeps the concrete types.)
struct ObjectHolder {
  std::optional<H5::Group> group;
  std::optional<H5::DataSet> dataset;
};

H5::H5Object* OpenObject(H5::H5File& file, const std::string& object, ObjectHolder* holder) {
  if (object.empty() || object == "/") return &file;
  H5O_info_t info;
  file.getObjinfo(object, info);
  if (info.type == H5O_TYPE_GROUP) return &holder->group.emplace(file.openGroup(object));
  return &holder->dataset.emplace(file.openDataSet(object));
}

// HDF5's shuffle filter (H5Z__filter_shuffle): byte j of element i goes to j * n + i, so the
// bytes of equal significance are adjacent; bytes beyond a whole element are copied as they are.
void ShuffleBytes(const std::uint8_t* src, std::size_t bytes, std::size_t element_size, std::uint8_t* dst) {
  const std::size_t n = bytes / element_size;
  if (element_size <= 1 || n <= 1) {
    std::memcpy(dst, src, bytes);
    return;
  }
  for (std::size_t j = 0; j < element_size; ++j) {
    std::uint8_t* out = dst + j * n;
    for (std::size_t i = 0; i < n; ++i) out[i] = src[i * element_size + j];
  }
  std::memcpy(dst + n * element_size, src + n * element_size, bytes - n * element_size);
}

// One chunk of a float32 dataset as the file stores it under the filters shuffle (optional) and
// deflate: `values` are the chunk's values (fewer than chunk_values at the dataset's edge, the
// rest is the fill value 0, as HDF5 stores edge chunks whole), little-endian on file. Pure
// computation (zlib, no HDF5, per-thread scratch): safe on any thread. "" or what went wrong.
std::string FilterFloat32Chunk(std::span<const float> values, std::size_t chunk_values, int level, bool shuffle,
                               std::vector<std::uint8_t>* out) {
  thread_local std::vector<std::uint8_t> padded, shuffled;
  const std::size_t bytes = chunk_values * sizeof(float);
  const std::uint8_t* input = reinterpret_cast<const std::uint8_t*>(values.data());
  if (values.size() != chunk_values || std::endian::native != std::endian::little) {
    padded.assign(bytes, 0);  // zero = the fill value of the edge chunk's unused part
    std::memcpy(padded.data(), values.data(), values.size() * sizeof(float));
    if constexpr (std::endian::native == std::endian::big) {
      for (std::size_t k = 0; k < values.size(); ++k) std::reverse(padded.data() + 4 * k, padded.data() + 4 * k + 4);
    }
    input = padded.data();
  }
  if (shuffle) {
    shuffled.resize(bytes);
    ShuffleBytes(input, bytes, sizeof(float), shuffled.data());
    input = shuffled.data();
  }
  uLongf size = compressBound(static_cast<uLong>(bytes));
  out->resize(size);
  const int rc = compress2(out->data(), &size, input, static_cast<uLong>(bytes), level);
  if (rc != Z_OK) return std::string("zlib compress2 failed (") + zError(rc) + ")";
  out->resize(size);
  return "";
}

}  // namespace

// ---- writer ---------------------------------------------------------------------------

struct H5Writer::Impl {
  std::string path;
  std::string tmp_path;
  H5::H5File file;
  bool committed = false;

  // Creates the groups on the way to `name` ("a/b/c" creates /a and /a/b).
  void MakeParents(const std::string& name) {
    std::size_t slash = name.find('/', 1);
    while (slash != std::string::npos) {
      const std::string group = name.substr(0, slash);
      if (!group.empty() && group != "/" && !file.nameExists(group)) {
        const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
        H5Pset_obj_track_times(gcpl, false);  // no timestamps: identical runs, identical bytes
        const hid_t g = H5Gcreate2(file.getId(), group.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
        H5Pclose(gcpl);
        if (g < 0) throw H5::GroupIException("H5Gcreate2", "cannot create group " + group);
        H5Gclose(g);
      }
      slash = name.find('/', slash + 1);
    }
  }

  // kInternal unless `values` fills the shape `dims` (and, with need_rank, dims is not empty).
  Status CheckShape(const std::string& name, std::size_t values, std::span<const std::uint64_t> dims,
                    bool need_rank) const {
    std::uint64_t count = 1;
    for (std::uint64_t d : dims) count *= d;
    if (count == values && !(need_rank && dims.empty())) return Status::Ok();
    return Status::Error(ErrorKind::kInternal, path + ": dataset " + name + " has " +
                                                   std::to_string(values) + " values for a shape of " +
                                                   std::to_string(count));
  }

  template <typename T>
  Status Write(const std::string& name, std::span<const T> data,
               std::span<const std::uint64_t> dims, const ChunkOptions* chunks = nullptr) {
    if (Status st = CheckShape(name, data.size(), dims, false); !st.ok()) return st;
    return Guard(ErrorKind::kIo, path, "cannot write dataset " + name, [&] {
      MakeParents(name);
      std::vector<hsize_t> shape(dims.begin(), dims.end());
      H5::DataSpace space(static_cast<int>(shape.size()), shape.data());
      H5::DSetCreatPropList dcpl;
      H5Pset_obj_track_times(dcpl.getId(), false);  // no timestamps: identical runs, identical bytes
      if (chunks != nullptr && !shape.empty() && shape[0] > 0) {
        std::vector<hsize_t> chunk = shape;
        chunk[0] = std::min<hsize_t>(shape[0], std::max<std::uint64_t>(1, chunks->rows));
        dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
        if (chunks->gzip_level > 0) {
          if (chunks->shuffle) dcpl.setShuffle();
          dcpl.setDeflate(static_cast<unsigned>(chunks->gzip_level));
        }
      }
      H5::DataSet set = file.createDataSet(name, FileTypeOf<T>(), space, dcpl);
      if (!data.empty()) set.write(data.data(), TypeOf<T>());
      return Status::Ok();
    });
  }

  // A chunked, shuffled + deflated float32 dataset whose chunks are filtered through
  // chunks.parallel and written with H5Dwrite_chunk (see ChunkOptions). Chunks are filtered a
  // batch at a time, so at most kBatch compressed chunks are held at once.
  Status WriteFloat32Precompressed(const std::string& name, std::span<const float> data,
                                   std::span<const std::uint64_t> dims, const ChunkOptions& chunks) {
    if (Status st = CheckShape(name, data.size(), dims, true); !st.ok()) return st;
    return Guard(ErrorKind::kIo, path, "cannot write dataset " + name, [&] {
      MakeParents(name);
      std::vector<hsize_t> shape(dims.begin(), dims.end());
      H5::DataSpace space(static_cast<int>(shape.size()), shape.data());
      H5::DSetCreatPropList dcpl;
      H5Pset_obj_track_times(dcpl.getId(), false);
      std::vector<hsize_t> chunk = shape;
      chunk[0] = std::min<hsize_t>(std::max<hsize_t>(shape[0], 1), std::max<std::uint64_t>(1, chunks.rows));
      dcpl.setChunk(static_cast<int>(chunk.size()), chunk.data());
      if (chunks.shuffle) dcpl.setShuffle();
      dcpl.setDeflate(static_cast<unsigned>(chunks.gzip_level));
      H5::DataSet set = file.createDataSet(name, FileTypeOf<float>(), space, dcpl);
      std::uint64_t row_values = 1;
      for (std::size_t k = 1; k < shape.size(); ++k) row_values *= shape[k];
      const std::uint64_t chunk_values = chunk[0] * row_values;
      const std::uint64_t n_chunks = (shape[0] + chunk[0] - 1) / chunk[0];
      constexpr std::uint64_t kBatch = 16;
      std::vector<std::vector<std::uint8_t>> filtered(kBatch);
      std::vector<std::string> errors(kBatch);
      for (std::uint64_t first = 0; first < n_chunks; first += kBatch) {
        const int in_batch = static_cast<int>(std::min(kBatch, n_chunks - first));
        chunks.parallel(in_batch, [&](int i) {
          const std::uint64_t begin = (first + static_cast<std::uint64_t>(i)) * chunk_values;
          const std::uint64_t end = std::min<std::uint64_t>(begin + chunk_values, data.size());
          errors[static_cast<std::size_t>(i)] =
              FilterFloat32Chunk(data.subspan(begin, end - begin), chunk_values, chunks.gzip_level, chunks.shuffle,
                                 &filtered[static_cast<std::size_t>(i)]);
        });
        for (int i = 0; i < in_batch; ++i) {
          const std::vector<std::uint8_t>& bytes = filtered[static_cast<std::size_t>(i)];
          if (!errors[static_cast<std::size_t>(i)].empty()) {
            return Status::Error(ErrorKind::kInternal, path + ": dataset " + name + ": " + errors[static_cast<std::size_t>(i)]);
          }
          std::vector<hsize_t> offset(shape.size(), 0);
          offset[0] = (first + static_cast<std::uint64_t>(i)) * chunk[0];
          if (H5Dwrite_chunk(set.getId(), H5P_DEFAULT, 0, offset.data(), bytes.size(), bytes.data()) < 0) {
            return Status::Error(ErrorKind::kIo, path + ": cannot write dataset " + name + ": H5Dwrite_chunk failed at row " +
                                                     std::to_string(offset[0]));
          }
        }
      }
      return Status::Ok();
    });
  }

  H5::H5Object* Object(const std::string& object, ObjectHolder* holder) {
    return OpenObject(file, object, holder);
  }
};

H5Writer::H5Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

H5Writer::~H5Writer() {
  if (impl_ && !impl_->committed) {
    try {
      impl_->file.close();
    } catch (const H5::Exception&) {
    }
    std::remove(impl_->tmp_path.c_str());
  }
}

Status H5Writer::Create(const std::string& path, std::unique_ptr<H5Writer>* out) {
  QuietHdf5();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->tmp_path = TemporaryPathFor(path);
  Status status = Guard(ErrorKind::kIo, path, "cannot create", [&] {
    // The 1.8 file format at least: an attribute larger than 64 KiB (a 10,000-joint name
    // list, the clip list of a shard of many short clips) then goes to dense storage instead
    // of failing to fit the object header. Every HDF5 since 1.8 (2008) and h5py reads it.
    H5::FileAccPropList fapl;
    H5Pset_libver_bounds(fapl.getId(), H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    H5::FileCreatPropList fcpl;
    H5Pset_obj_track_times(fcpl.getId(), false);  // nor on the root group
    impl->file = H5::H5File(impl->tmp_path, H5F_ACC_TRUNC, fcpl, fapl);
    return Status::Ok();
  });
  if (!status.ok()) return status;
  out->reset(new H5Writer(std::move(impl)));
  return Status::Ok();
}

Status H5Writer::WriteFloat32(const std::string& name, std::span<const float> data,
                              std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}
Status H5Writer::WriteFloat32Chunked(const std::string& name, std::span<const float> data,
                                     std::span<const std::uint64_t> dims, const ChunkOptions& chunks) {
  if (chunks.gzip_level > 0 && chunks.parallel && !dims.empty() && dims[0] > 0) {
    return impl_->WriteFloat32Precompressed(name, data, dims, chunks);
  }
  return impl_->Write(name, data, dims, &chunks);
}
Status H5Writer::WriteFloat64(const std::string& name, std::span<const double> data,
                              std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}
Status H5Writer::WriteInt32(const std::string& name, std::span<const std::int32_t> data,
                            std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}
Status H5Writer::WriteUInt8(const std::string& name, std::span<const std::uint8_t> data,
                            std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}
Status H5Writer::WriteUInt16(const std::string& name, std::span<const std::uint16_t> data,
                             std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}
Status H5Writer::WriteUInt32(const std::string& name, std::span<const std::uint32_t> data,
                             std::span<const std::uint64_t> dims) {
  return impl_->Write(name, data, dims);
}

Status H5Writer::SetAttribute(const std::string& object, const std::string& name,
                              const std::string& value) {
  return Guard(ErrorKind::kIo, impl_->path, "cannot write attribute " + name, [&] {
    ObjectHolder holder;
    H5::H5Object* target = impl_->Object(object, &holder);
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    type.setCset(H5T_CSET_UTF8);
    H5::Attribute attr = target->createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
    attr.write(type, value);
    return Status::Ok();
  });
}

Status H5Writer::SetAttribute(const std::string& object, const std::string& name,
                              const std::vector<std::string>& values) {
  return Guard(ErrorKind::kIo, impl_->path, "cannot write attribute " + name, [&] {
    ObjectHolder holder;
    H5::H5Object* target = impl_->Object(object, &holder);
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    type.setCset(H5T_CSET_UTF8);
    const hsize_t n = values.size();
    H5::DataSpace space(1, &n);
    std::vector<const char*> ptrs;
    ptrs.reserve(values.size());
    for (const std::string& v : values) ptrs.push_back(v.c_str());
    H5::Attribute attr = target->createAttribute(name, type, space);
    if (!ptrs.empty()) attr.write(type, ptrs.data());
    return Status::Ok();
  });
}

Status H5Writer::SetAttribute(const std::string& object, const std::string& name,
                              std::span<const std::int32_t> values) {
  return Guard(ErrorKind::kIo, impl_->path, "cannot write attribute " + name, [&] {
    ObjectHolder holder;
    H5::H5Object* target = impl_->Object(object, &holder);
    const hsize_t n = values.size();
    H5::DataSpace space(1, &n);
    H5::Attribute attr = target->createAttribute(name, H5::PredType::STD_I32LE, space);
    if (!values.empty()) attr.write(H5::PredType::NATIVE_INT32, values.data());
    return Status::Ok();
  });
}

Status H5Writer::SetAttribute(const std::string& object, const std::string& name, double value) {
  return Guard(ErrorKind::kIo, impl_->path, "cannot write attribute " + name, [&] {
    ObjectHolder holder;
    H5::H5Object* target = impl_->Object(object, &holder);
    H5::Attribute attr =
        target->createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_SCALAR));
    attr.write(H5::PredType::NATIVE_DOUBLE, &value);
    return Status::Ok();
  });
}

Status H5Writer::Commit() {
  Status status = Guard(ErrorKind::kIo, impl_->path, "cannot close", [&] {
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    impl_->file.close();
    return Status::Ok();
  });
  if (!status.ok()) return status;
  if (std::rename(impl_->tmp_path.c_str(), impl_->path.c_str()) != 0) {
    return Status::Error(ErrorKind::kIo, impl_->path + ": cannot rename the temporary file into place");
  }
  impl_->committed = true;
  return Status::Ok();
}

// ---- reader ---------------------------------------------------------------------------

struct H5Reader::Impl {
  std::string path;
  H5::H5File file;

  template <typename T>
  Status Read(const std::string& name, std::vector<T>* data, std::vector<std::uint64_t>* dims) {
    return Guard(ErrorKind::kBadInput, path, "cannot read dataset " + name, [&] {
      H5::DataSet set = file.openDataSet(name);
      H5::DataSpace space = set.getSpace();
      const int rank = space.getSimpleExtentNdims();
      std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
      space.getSimpleExtentDims(shape.data());
      std::uint64_t count = 1;
      dims->assign(shape.begin(), shape.end());
      for (hsize_t d : shape) count *= d;
      data->resize(count);
      if (count != 0) set.read(data->data(), TypeOf<T>());
      return Status::Ok();
    });
  }

  H5::H5Object* Object(const std::string& object, ObjectHolder* holder) {
    return OpenObject(file, object, holder);
  }
};

H5Reader::H5Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H5Reader::~H5Reader() = default;

Status H5Reader::Open(const std::string& path, std::unique_ptr<H5Reader>* out) {
  QuietHdf5();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (::access(path.c_str(), R_OK) != 0) {
    return Status::Error(ErrorKind::kBadInput, path + ": cannot open");
  }
  Status status = Guard(ErrorKind::kBadInput, path, "not a readable HDF5 file", [&] {
    impl->file = H5::H5File(path, H5F_ACC_RDONLY);
    return Status::Ok();
  });
  if (!status.ok()) return status;
  out->reset(new H5Reader(std::move(impl)));
  return Status::Ok();
}

bool H5Reader::Exists(const std::string& name) const {
  try {
    return impl_->file.nameExists(name);
  } catch (const H5::Exception&) {
    return false;
  }
}

Status H5Reader::Shape(const std::string& name, std::vector<std::uint64_t>* dims) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read dataset " + name, [&] {
    H5::DataSpace space = impl_->file.openDataSet(name).getSpace();
    std::vector<hsize_t> shape(static_cast<std::size_t>(space.getSimpleExtentNdims()));
    space.getSimpleExtentDims(shape.data());
    dims->assign(shape.begin(), shape.end());
    return Status::Ok();
  });
}

Status H5Reader::ReadFloat32(const std::string& name, std::vector<float>* data,
                             std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}
Status H5Reader::ReadFloat64(const std::string& name, std::vector<double>* data,
                             std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}
Status H5Reader::ReadInt32(const std::string& name, std::vector<std::int32_t>* data,
                           std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}
Status H5Reader::ReadUInt8(const std::string& name, std::vector<std::uint8_t>* data,
                           std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}
Status H5Reader::ReadUInt16(const std::string& name, std::vector<std::uint16_t>* data,
                            std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}
Status H5Reader::ReadUInt32(const std::string& name, std::vector<std::uint32_t>* data,
                            std::vector<std::uint64_t>* dims) const {
  return impl_->Read(name, data, dims);
}

Status H5Reader::ReadFloat32Rows(const std::string& name, std::uint64_t first_row,
                                 std::uint64_t row_count, std::vector<float>* data) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read rows of dataset " + name, [&] {
    H5::DataSet set = impl_->file.openDataSet(name);
    H5::DataSpace file_space = set.getSpace();
    const int rank = file_space.getSimpleExtentNdims();
    if (rank < 1) throw H5::DataSetIException("ReadFloat32Rows", "a scalar dataset has no rows");
    std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
    file_space.getSimpleExtentDims(shape.data());
    if (first_row > shape[0] || row_count > shape[0] - first_row) {
      return Status::Error(ErrorKind::kBadInput,
                           impl_->path + ": " + name + ": rows [" + std::to_string(first_row) + ", " +
                               std::to_string(first_row + row_count) + ") outside its " +
                               std::to_string(shape[0]) + " rows");
    }
    std::vector<hsize_t> start(shape.size(), 0), count = shape;
    start[0] = first_row;
    count[0] = row_count;
    std::uint64_t values = 1;
    for (hsize_t d : count) values *= d;
    data->resize(values);
    if (values == 0) return Status::Ok();
    file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
    H5::DataSpace memory_space(rank, count.data());
    set.read(data->data(), H5::PredType::NATIVE_FLOAT, memory_space, file_space);
    return Status::Ok();
  });
}

Status H5Reader::ChunkRows(const std::string& name, std::uint64_t* rows) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read dataset " + name, [&] {
    H5::DataSet set = impl_->file.openDataSet(name);
    H5::DSetCreatPropList dcpl = set.getCreatePlist();
    *rows = 0;
    if (dcpl.getLayout() == H5D_CHUNKED) {
      const int rank = set.getSpace().getSimpleExtentNdims();
      std::vector<hsize_t> chunk(static_cast<std::size_t>(std::max(rank, 1)));
      dcpl.getChunk(rank, chunk.data());
      *rows = chunk[0];
    }
    return Status::Ok();
  });
}

Status H5Reader::GetAttribute(const std::string& object, const std::string& name,
                              std::string* value) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read attribute " + name, [&] {
    ObjectHolder holder;
    H5::Attribute attr = impl_->Object(object, &holder)->openAttribute(name);
    attr.read(attr.getStrType(), *value);
    return Status::Ok();
  });
}

Status H5Reader::GetAttribute(const std::string& object, const std::string& name,
                              std::vector<std::string>* values) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read attribute " + name, [&] {
    ObjectHolder holder;
    H5::Attribute attr = impl_->Object(object, &holder)->openAttribute(name);
    H5::DataSpace space = attr.getSpace();
    const hssize_t n = space.getSimpleExtentNpoints();
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    // The file's character set: HDF5 does not convert between ASCII and UTF-8 strings (an
    // attribute in dense storage fails to read otherwise).
    type.setCset(attr.getStrType().getCset());
    std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
    if (n > 0) attr.read(type, ptrs.data());
    values->clear();
    for (char* p : ptrs) {
      values->emplace_back(p ? p : "");
    }
    if (n > 0) {
      H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
    }
    return Status::Ok();
  });
}

Status H5Reader::GetAttribute(const std::string& object, const std::string& name,
                              std::vector<std::int32_t>* values) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read attribute " + name, [&] {
    ObjectHolder holder;
    H5::Attribute attr = impl_->Object(object, &holder)->openAttribute(name);
    values->resize(static_cast<std::size_t>(attr.getSpace().getSimpleExtentNpoints()));
    if (!values->empty()) attr.read(H5::PredType::NATIVE_INT32, values->data());
    return Status::Ok();
  });
}

Status H5Reader::GetAttribute(const std::string& object, const std::string& name,
                              double* value) const {
  return Guard(ErrorKind::kBadInput, impl_->path, "cannot read attribute " + name, [&] {
    ObjectHolder holder;
    H5::Attribute attr = impl_->Object(object, &holder)->openAttribute(name);
    attr.read(H5::PredType::NATIVE_DOUBLE, value);
    return Status::Ok();
  });
}

}  // namespace mocapforge::formats
