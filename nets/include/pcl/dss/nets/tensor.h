/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/half.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Element type of a Tensor. Half and bfloat16 are stored as raw 16-bit patterns (std::uint16_t). */
enum class DType
{
  Float32,
  Float16,
  BFloat16
};

/** \brief Where a Tensor's storage lives. */
enum class Device
{
  CPU,
  CUDA
};

/** \brief Bytes per element of \a t (4 or 2). */
std::size_t
dtypeSize (DType t);

/** \brief "float32", "float16" or "bfloat16". */
const char*
toString (DType t);

/** \brief "cpu" or "cuda". */
const char*
toString (Device d);

/** \brief Convert \a n host elements from \a src (type \a st) to \a dst (type \a dt); src and dst may not overlap
 *  unless st == dt. */
void
convertHost (const void* src, DType st, void* dst, DType dt, std::size_t n);

/** \brief Shape of a tensor: NC[D]HW, row-major, last dimension fastest. An empty shape means "no elements". */
using Shape = std::vector<std::int64_t>;

/** \brief "[1, 3, 208, 208, 100]". */
std::string
shapeToString (const Shape& s);

/** \brief Product of the dimensions (0 for an empty shape); throws InvalidInput on a negative dimension or
 *  overflow. */
std::int64_t
shapeNumel (const Shape& s);

/** \brief Reference-counted raw storage of a Tensor (host: 64-byte aligned malloc; CUDA: the device hooks of
 *  pcl/dss/nets/device_memory.h). Freed when the last Tensor using it goes away. */
class Storage
{
public:
  using Ptr = std::shared_ptr<Storage>;

  /** \brief Allocate \a bytes on \a device (contents undefined). Throws InvalidInput for CUDA without CUDA. */
  Storage (std::size_t bytes, Device device);
  ~Storage ();
  Storage (const Storage&) = delete;
  Storage&
  operator= (const Storage&)
      = delete;

  /** \brief Start of the allocation. */
  void*
  ptr () const
  {
    return ptr_;
  }
  /** \brief Capacity in bytes. */
  std::size_t
  bytes () const
  {
    return bytes_;
  }
  /** \brief Where the allocation lives. */
  Device
  device () const
  {
    return device_;
  }
  /** \brief How a backend laid the bytes out when they are not plain row-major (e.g. oneDNN's blocked memory
   *  descriptor, set by the layer that wrote them and read by the layers that take the blob in that layout); null:
   *  plain or not recorded. Opaque to Tensor; views of the storage see the same layout. */
  const std::shared_ptr<const void>&
  layout () const
  {
    return layout_;
  }
  /** \brief Record the layout of the bytes now held (see layout()). */
  void
  setLayout (std::shared_ptr<const void> layout)
  {
    layout_ = std::move (layout);
  }

private:
  void* ptr_ = nullptr;
  std::size_t bytes_ = 0;
  Device device_ = Device::CPU;
  std::shared_ptr<const void> layout_;
};

/** \brief An n-dimensional array (NC[D]HW, row-major) of float32 / float16 / bfloat16 on the host or a CUDA
 *  device, with shared RAII storage.
 *
 * Copying a Tensor is shallow (both share the storage, like Caffe's blobs or torch tensors); use clone() for a deep
 * copy. Storage is allocated lazily: resize() only records the shape (keeping the old storage when it is large
 * enough), the first raw()/data() allocates. This lets a Net infer every shape first and then plan its memory.
 */
class Tensor
{
public:
  /** \brief An empty float32 CPU tensor (no elements, no storage). */
  Tensor () = default;
  /** \brief A tensor of \a shape (contents undefined until written; see zero()). */
  explicit Tensor (const Shape& shape, DType dtype = DType::Float32, Device device = Device::CPU);

  /** \brief A tensor of \a shape filled with zeros. */
  static Tensor
  zeros (const Shape& shape, DType dtype = DType::Float32, Device device = Device::CPU);

  /** \brief A float32 CPU tensor holding a copy of \a values (numel must match). */
  static Tensor
  fromVector (const Shape& shape, const std::vector<float>& values);

  /** \brief The shape. */
  const Shape&
  shape () const
  {
    return shape_;
  }
  /** \brief Number of dimensions. */
  int
  rank () const
  {
    return static_cast<int> (shape_.size ());
  }
  /** \brief Dimension \a i; negative counts from the end. Throws InvalidInput when out of range. */
  std::int64_t
  dim (int i) const;
  /** \brief Number of elements (0 when the shape is empty). */
  std::int64_t
  numel () const
  {
    return numel_;
  }
  /** \brief numel() * dtypeSize(dtype()). */
  std::size_t
  bytes () const
  {
    return static_cast<std::size_t> (numel_) * dtypeSize (dtype_);
  }
  /** \brief Element type. */
  DType
  dtype () const
  {
    return dtype_;
  }
  /** \brief Where the data lives. */
  Device
  device () const
  {
    return device_;
  }
  /** \brief True when the tensor has no elements. */
  bool
  empty () const
  {
    return numel_ == 0;
  }
  /** \brief True when storage has been allocated (or attached). */
  bool
  allocated () const
  {
    return static_cast<bool> (storage_);
  }
  /** \brief "[2, 3] float32 cpu". */
  std::string
  toString () const;

  /** \brief Change the shape. Keeps the storage when it holds enough bytes, else drops it (reallocated lazily).
   *  Contents are undefined afterwards unless the storage was kept and numel did not change. */
  void
  resize (const Shape& shape);
  /** \brief Change the shape, dtype and device as in resize(). */
  void
  resize (const Shape& shape, DType dtype, Device device);
  /** \brief A tensor sharing this one's storage with another shape of the same numel (allocates first). */
  Tensor
  view (const Shape& shape) const;
  /** \brief Allocate storage now if it is missing (no-op when allocated or empty). */
  void
  allocate () const;
  /** \brief Drop the storage (the shape is kept; the next access allocates again). */
  void
  release ();
  /** \brief Use \a storage (capacity >= bytes(), same device) instead of the own one; for memory planning. */
  void
  setStorage (Storage::Ptr storage);
  /** \brief The backend layout recorded on the storage (Storage::layout; null without storage). */
  std::shared_ptr<const void>
  layout () const
  {
    return storage_ ? storage_->layout () : nullptr;
  }
  /** \brief Record \a layout on the storage (allocates first; see Storage::layout). */
  void
  setLayout (std::shared_ptr<const void> layout) const
  {
    allocate ();
    if (storage_)
      storage_->setLayout (std::move (layout));
  }
  /** \brief The storage (may be null before allocation). */
  const Storage::Ptr&
  storage () const
  {
    return storage_;
  }

  /** \brief Raw pointer to the first element (host or device); allocates when needed; nullptr when empty. */
  void*
  raw ();
  /** \brief Raw pointer to the first element (host or device); allocates when needed; nullptr when empty. */
  const void*
  raw () const;
  /** \brief Typed host pointer: T must be float for Float32 and std::uint16_t for Float16/BFloat16, and the
   *  tensor must be on the CPU, else InvalidInput. */
  template <typename T>
  T*
  data ();
  /** \brief Typed host pointer (const); same checks as data(). */
  template <typename T>
  const T*
  data () const;

  /** \brief A copy on \a device (a shallow copy of *this when it already is there). */
  Tensor
  to (Device device) const;
  /** \brief A copy converted to \a dtype, on the same device (a shallow copy of *this when dtype matches). */
  Tensor
  cast (DType dtype) const;
  /** \brief A deep copy (same dtype and device). */
  Tensor
  clone () const;
  /** \brief Copy the values of \a other into this tensor, converting dtype and device as needed; numel must match
   *  (the shape of *this is kept). */
  void
  copyFrom (const Tensor& other);
  /** \brief All elements to \a value (rounded to the dtype). */
  void
  fill (float value);
  /** \brief All elements to zero. */
  void
  zero ();
  /** \brief Host copy of the values as float (any dtype, any device). */
  std::vector<float>
  toVector () const;
  /** \brief True when both have the same shape. */
  bool
  sameShape (const Tensor& other) const
  {
    return shape_ == other.shape_;
  }

private:
  void
  checkHost (DType want, const char* where) const;

  Shape shape_;
  std::int64_t numel_ = 0;
  DType dtype_ = DType::Float32;
  Device device_ = Device::CPU;
  mutable Storage::Ptr storage_;
};

} // namespace dss
} // namespace pcl
