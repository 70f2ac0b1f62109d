# SPDX-License-Identifier: Apache-2.0
# caustics_image: EXR output/input (the only OpenEXR user) and PNG previews (zlib).
find_package(ZLIB REQUIRED)
add_library(caustics_image STATIC exr_io.cpp)
target_link_libraries(caustics_image
  PUBLIC caustics_common
  PRIVATE OpenEXR::OpenEXR ZLIB::ZLIB caustics_warnings)
