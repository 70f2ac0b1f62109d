# SPDX-License-Identifier: Apache-2.0
# Image tests: EXR round trips, AOVs, attributes, failures; PNG previews.
find_package(ZLIB REQUIRED)
caustics_add_unit_test(unit_image_tests exr_io_test.cpp)
target_link_libraries(unit_image_tests PRIVATE caustics_image ZLIB::ZLIB)
