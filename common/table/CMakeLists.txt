# SPDX-License-Identifier: Apache-2.0
# Table: tuple ids, CSR layout, builder (sum, round up, sort), serialization, CSV export,
# per-cell sampler (gamma, bins).
target_sources(caustics_common PRIVATE
  cell_sampler.cpp
  key_text.cpp
  table.cpp
  table_builder.cpp
  table_csv.cpp
  table_io.cpp
  tuple_space.cpp)
