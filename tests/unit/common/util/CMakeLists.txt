# SPDX-License-Identifier: Apache-2.0
# common/util: the output-file checks and renames (real files, FIFOs and hard links in a
# temp dir), the message excerpts, and the HOST:PORT grammar shared by caustics-server and
# the clients; the huge-page buffers of the table builder.
caustics_add_unit_test(unit_util_tests excerpt_test.cpp host_port_test.cpp
  huge_buffer_test.cpp output_files_test.cpp)
