# SPDX-License-Identifier: Apache-2.0
# The service's precompute-request checks (server/jobs/scene_slice) against the scene
# parser: one rule for the bound parameters (issue 14, defect 7).
caustics_add_unit_test(unit_jobs_tests bound_params_rule_test.cpp)
target_link_libraries(unit_jobs_tests PRIVATE caustics_server_lib)
