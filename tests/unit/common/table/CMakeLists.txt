# SPDX-License-Identifier: Apache-2.0
# Table tests: rounding, tuple ids, builder, serialization, CSV export, cell sampler.
caustics_add_unit_test(unit_table_tests
  cell_sampler_test.cpp
  rounding_test.cpp
  table_builder_test.cpp
  table_csv_test.cpp
  table_format_v1_test.cpp
  table_io_test.cpp
  tuple_space_test.cpp)
