# SPDX-License-Identifier: Apache-2.0
# Utility tests: the HOST:PORT grammar shared by caustics-server and the clients.
caustics_add_unit_test(unit_util_tests host_port_test.cpp)
