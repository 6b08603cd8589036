/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <stdexcept>
#include <string>

namespace pcl {
namespace dss {

/** \brief Base of every exception pcl_dss throws. what() is one line: "[where] file: problem". */
class Exception : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/** \brief A file could not be read or written, or its content is malformed. */
class IOError : public Exception
{
public:
  IOError (const std::string& file, const std::string& problem)
  : Exception (file + ": " + problem), file_ (file)
  {}
  const std::string&
  file () const
  {
    return file_;
  }

private:
  std::string file_;
};

/** \brief An argument is out of its valid range (empty cloud, invalid box, bad grid, wrong shape ...). */
class InvalidInput : public Exception
{
public:
  using Exception::Exception;
};

} // namespace dss
} // namespace pcl

/** \brief Throw \a ExceptionType with a PCL_ERROR-style message "[function] text". */
#define DSS_THROW(ExceptionType, where, text) throw ExceptionType (std::string ("[") + (where) + "] " + (text))
