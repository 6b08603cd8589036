/*
 * pcl_dss: the 16-bit float formats (IEEE binary16 and bfloat16) shared by the TSDF volumes and the nets' tensors.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdint>

namespace pcl {
namespace dss {

/** \brief IEEE binary32 -> binary16, round to nearest even (the rounding of CUDA's __float2half_rn); overflow goes to
 * inf, NaN stays a quiet NaN with its top payload bits. */
std::uint16_t
floatToHalf (float f);

/** \brief IEEE binary16 -> binary32 (exact, subnormals included). */
float
halfToFloat (std::uint16_t h);

/** \brief binary32 -> bfloat16 (the top 16 bits of a binary32), round to nearest even; overflow goes to inf, NaN
 * stays a quiet NaN with its top payload bits. */
std::uint16_t
floatToBFloat16 (float f);

/** \brief bfloat16 -> binary32 (exact). */
float
bfloat16ToFloat (std::uint16_t b);

} // namespace dss
} // namespace pcl
