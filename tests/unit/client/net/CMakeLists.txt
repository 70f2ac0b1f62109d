# SPDX-License-Identifier: Apache-2.0
# Worker-side cache client pieces that need no server: per-table requests and their keys,
# the wire form of a request, the default cache location.
caustics_add_unit_test(unit_net_tests table_spec_test.cpp band_assembly_test.cpp)
target_link_libraries(unit_net_tests PRIVATE caustics_net_embedded caustics_proto_codec)
