// The one place that includes the OpenCL C++ bindings, with the project's settings.
#pragma once

#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>

#include <string>

namespace vdbmarch::device {
/// "CL_OUT_OF_RESOURCES (-5)" for an OpenCL error code.
std::string errorName(cl_int code);
}  // namespace vdbmarch::device
