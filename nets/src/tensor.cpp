/*
 * pcl_dss: Tensor and Storage (the 16-bit float conversions are common's half.h).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/tensor.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <sstream>

namespace pcl {
namespace dss {

std::size_t
dtypeSize (DType t)
{
  return t == DType::Float32 ? 4u : 2u;
}

const char*
toString (DType t)
{
  switch (t) {
  case DType::Float32:
    return "float32";
  case DType::Float16:
    return "float16";
  case DType::BFloat16:
    return "bfloat16";
  }
  return "?";
}

const char*
toString (Device d)
{
  return d == Device::CPU ? "cpu" : "cuda";
}

void
convertHost (const void* src, DType st, void* dst, DType dt, std::size_t n)
{
  if (n == 0)
    return;
  if (st == dt) {
    std::memmove (dst, src, n * dtypeSize (st));
    return;
  }
  // via float; the 16-bit -> 16-bit case goes element by element, so no temporary is needed
  auto get = [&] (std::size_t i) -> float {
    switch (st) {
    case DType::Float32:
      return static_cast<const float*> (src)[i];
    case DType::Float16:
      return halfToFloat (static_cast<const std::uint16_t*> (src)[i]);
    case DType::BFloat16:
      return bfloat16ToFloat (static_cast<const std::uint16_t*> (src)[i]);
    }
    return 0.f;
  };
  switch (dt) {
  case DType::Float32: {
    float* d = static_cast<float*> (dst);
    for (std::size_t i = 0; i < n; ++i)
      d[i] = get (i);
    break;
  }
  case DType::Float16: {
    std::uint16_t* d = static_cast<std::uint16_t*> (dst);
    for (std::size_t i = 0; i < n; ++i)
      d[i] = floatToHalf (get (i));
    break;
  }
  case DType::BFloat16: {
    std::uint16_t* d = static_cast<std::uint16_t*> (dst);
    for (std::size_t i = 0; i < n; ++i)
      d[i] = floatToBFloat16 (get (i));
    break;
  }
  }
}

std::string
shapeToString (const Shape& s)
{
  std::ostringstream o;
  o << '[';
  for (std::size_t i = 0; i < s.size (); ++i)
    o << (i ? ", " : "") << s[i];
  o << ']';
  return o.str ();
}

std::int64_t
shapeNumel (const Shape& s)
{
  if (s.empty ())
    return 0;
  std::int64_t n = 1;
  for (std::int64_t d : s) {
    if (d < 0)
      DSS_THROW (InvalidInput, "pcl::dss::shapeNumel", "negative dimension in shape " + shapeToString (s));
    if (d != 0 && n > std::numeric_limits<std::int64_t>::max () / 8 / d)
      DSS_THROW (InvalidInput, "pcl::dss::shapeNumel", "shape " + shapeToString (s) + " is too large");
    n *= d;
  }
  return n;
}

// ------------------------------------------------------------------------------------------------------------
Storage::Storage (std::size_t bytes, Device device) : bytes_ (bytes), device_ (device)
{
  if (bytes == 0)
    return;
  if (device == Device::CPU) {
    const std::size_t rounded = (bytes + 63u) / 64u * 64u;
    ptr_ = std::aligned_alloc (64, rounded);
    if (!ptr_)
      DSS_THROW (Exception, "pcl::dss::Storage::Storage",
                 "out of host memory allocating " + std::to_string (bytes) + " bytes");
  }
  else {
    ptr_ = device::allocate (bytes);
  }
}

Storage::~Storage ()
{
  if (!ptr_)
    return;
  if (device_ == Device::CPU)
    std::free (ptr_);
  else
    device::free (ptr_);
}

// ------------------------------------------------------------------------------------------------------------
Tensor::Tensor (const Shape& shape, DType dtype, Device device)
: shape_ (shape), numel_ (shapeNumel (shape)), dtype_ (dtype), device_ (device)
{}

Tensor
Tensor::zeros (const Shape& shape, DType dtype, Device device)
{
  Tensor t (shape, dtype, device);
  t.zero ();
  return t;
}

Tensor
Tensor::fromVector (const Shape& shape, const std::vector<float>& values)
{
  Tensor t (shape);
  if (static_cast<std::int64_t> (values.size ()) != t.numel ())
    DSS_THROW (InvalidInput, "pcl::dss::Tensor::fromVector",
               std::to_string (values.size ()) + " values for shape " + shapeToString (shape));
  if (!values.empty ())
    std::memcpy (t.raw (), values.data (), values.size () * sizeof (float));
  return t;
}

std::int64_t
Tensor::dim (int i) const
{
  const int r = rank ();
  const int j = i < 0 ? i + r : i;
  if (j < 0 || j >= r)
    DSS_THROW (InvalidInput, "pcl::dss::Tensor::dim",
               "axis " + std::to_string (i) + " out of range for shape " + shapeToString (shape_));
  return shape_[static_cast<std::size_t> (j)];
}

std::string
Tensor::toString () const
{
  return shapeToString (shape_) + " " + pcl::dss::toString (dtype_) + " " + pcl::dss::toString (device_);
}

void
Tensor::resize (const Shape& shape)
{
  const std::int64_t n = shapeNumel (shape);
  shape_ = shape;
  numel_ = n;
  if (storage_ && storage_->bytes () < bytes ())
    storage_.reset ();
}

void
Tensor::resize (const Shape& shape, DType dtype, Device device)
{
  if (dtype != dtype_ || device != device_)
    storage_.reset ();
  dtype_ = dtype;
  device_ = device;
  resize (shape);
}

Tensor
Tensor::view (const Shape& shape) const
{
  if (shapeNumel (shape) != numel_)
    DSS_THROW (InvalidInput, "pcl::dss::Tensor::view",
               "cannot view " + shapeToString (shape_) + " as " + shapeToString (shape) + " (element counts differ)");
  allocate ();
  Tensor t = *this;
  t.shape_ = shape;
  return t;
}

void
Tensor::allocate () const
{
  if (!storage_ && numel_ > 0)
    storage_ = std::make_shared<Storage> (bytes (), device_);
}

void
Tensor::release ()
{
  storage_.reset ();
}

void
Tensor::setStorage (Storage::Ptr storage)
{
  if (storage && (storage->device () != device_ || storage->bytes () < bytes ()))
    DSS_THROW (InvalidInput, "pcl::dss::Tensor::setStorage",
               "storage of " + std::to_string (storage->bytes ()) + " bytes on " + pcl::dss::toString (storage->device ()) +
                   " cannot hold " + toString ());
  storage_ = std::move (storage);
}

void*
Tensor::raw ()
{
  allocate ();
  return storage_ ? storage_->ptr () : nullptr;
}

const void*
Tensor::raw () const
{
  allocate ();
  return storage_ ? storage_->ptr () : nullptr;
}

void
Tensor::checkHost (DType want, const char* where) const
{
  if (device_ != Device::CPU)
    DSS_THROW (InvalidInput, where, "host access to a tensor on " + std::string (pcl::dss::toString (device_)));
  const bool ok = (want == DType::Float32) ? dtype_ == DType::Float32 : dtype_ != DType::Float32;
  if (!ok)
    DSS_THROW (InvalidInput, where,
               std::string ("element type does not match the tensor's dtype ") + pcl::dss::toString (dtype_));
}

template <>
float*
Tensor::data<float> ()
{
  checkHost (DType::Float32, "pcl::dss::Tensor::data");
  return static_cast<float*> (raw ());
}
template <>
const float*
Tensor::data<float> () const
{
  checkHost (DType::Float32, "pcl::dss::Tensor::data");
  return static_cast<const float*> (raw ());
}
template <>
std::uint16_t*
Tensor::data<std::uint16_t> ()
{
  checkHost (DType::Float16, "pcl::dss::Tensor::data");
  return static_cast<std::uint16_t*> (raw ());
}
template <>
const std::uint16_t*
Tensor::data<std::uint16_t> () const
{
  checkHost (DType::Float16, "pcl::dss::Tensor::data");
  return static_cast<const std::uint16_t*> (raw ());
}

Tensor
Tensor::to (Device device) const
{
  if (device == device_)
    return *this;
  Tensor t (shape_, dtype_, device);
  t.copyFrom (*this);
  return t;
}

Tensor
Tensor::cast (DType dtype) const
{
  if (dtype == dtype_)
    return *this;
  Tensor t (shape_, dtype, device_);
  t.copyFrom (*this);
  return t;
}

Tensor
Tensor::clone () const
{
  Tensor t (shape_, dtype_, device_);
  t.copyFrom (*this);
  return t;
}

void
Tensor::copyFrom (const Tensor& other)
{
  if (other.numel_ != numel_)
    DSS_THROW (InvalidInput, "pcl::dss::Tensor::copyFrom",
               "cannot copy " + other.toString () + " into " + toString () + " (element counts differ)");
  if (numel_ == 0)
    return;
  const std::size_t n = static_cast<std::size_t> (numel_);
  void* d = raw ();
  const void* s = other.raw ();
  if (d == s && dtype_ == other.dtype_ && device_ == other.device_)
    return;
  if (device_ == Device::CPU && other.device_ == Device::CPU) {
    convertHost (s, other.dtype_, d, dtype_, n);
  }
  else if (device_ == Device::CUDA && other.device_ == Device::CUDA) {
    if (dtype_ == other.dtype_)
      device::copyDeviceToDevice (d, s, bytes ());
    else
      device::convert (s, other.dtype_, d, dtype_, n);
  }
  else if (device_ == Device::CUDA) { // host -> device: convert on the host first
    if (dtype_ == other.dtype_)
      device::copyToDevice (d, s, bytes ());
    else {
      Tensor tmp (shape_, dtype_, Device::CPU);
      convertHost (s, other.dtype_, tmp.raw (), dtype_, n);
      device::copyToDevice (d, tmp.raw (), bytes ());
    }
  }
  else { // device -> host
    if (dtype_ == other.dtype_)
      device::copyToHost (d, s, bytes ());
    else {
      Tensor tmp (other.shape_, other.dtype_, Device::CPU);
      device::copyToHost (tmp.raw (), s, other.bytes ());
      convertHost (tmp.raw (), other.dtype_, d, dtype_, n);
    }
  }
}

void
Tensor::fill (float value)
{
  if (numel_ == 0)
    return;
  const std::size_t n = static_cast<std::size_t> (numel_);
  if (device_ == Device::CUDA) {
    device::fill (raw (), dtype_, n, value);
    return;
  }
  if (dtype_ == DType::Float32) {
    float* p = static_cast<float*> (raw ());
    for (std::size_t i = 0; i < n; ++i)
      p[i] = value;
  }
  else {
    const std::uint16_t v = dtype_ == DType::Float16 ? floatToHalf (value) : floatToBFloat16 (value);
    std::uint16_t* p = static_cast<std::uint16_t*> (raw ());
    for (std::size_t i = 0; i < n; ++i)
      p[i] = v;
  }
}

void
Tensor::zero ()
{
  if (numel_ == 0)
    return;
  if (device_ == Device::CUDA)
    device::fill (raw (), dtype_, static_cast<std::size_t> (numel_), 0.f);
  else
    std::memset (raw (), 0, bytes ());
}

std::vector<float>
Tensor::toVector () const
{
  std::vector<float> v (static_cast<std::size_t> (numel_));
  if (numel_ == 0)
    return v;
  Tensor host = Tensor::fromVector ({numel_}, v);
  host.copyFrom (*this);
  std::memcpy (v.data (), host.raw (), v.size () * sizeof (float));
  return v;
}

} // namespace dss
} // namespace pcl
