# SPDX-License-Identifier: Apache-2.0
# Benchmark commands (measurements, never timed tests).
add_executable(caustics-bounds-bench bounds_bench.cpp)
target_link_libraries(caustics-bounds-bench PRIVATE caustics_test_support caustics_warnings)
# Smoke test: the harness runs end to end on a tiny scene (no timing asserted).
add_test(NAME bounds_bench_smoke
  COMMAND caustics-bounds-bench ${PROJECT_SOURCE_DIR}/tests/bench/scenes/plane1k_coarse.json
          --samples 2000 --threads 1,2)
set_tests_properties(bounds_bench_smoke PROPERTIES LABELS "bench;smoke")

# Throughput of the exact path solver (solve_paths) on the Plane scene; the unit test
# SpecularSolveCases.Plane1kTracedTargetsAreFound checks the same loop's results.
add_executable(caustics-solve-throughput solve_throughput_bench.cpp)
target_link_libraries(caustics-solve-throughput PRIVATE caustics_test_support caustics_warnings)
# Smoke test: two targets, one repetition; exit 0 means every traced path was found
# again (no timing asserted).
add_test(NAME solve_throughput_smoke
  COMMAND caustics-solve-throughput ${CAUSTICS_TEST_MESHES_DIR}/plane1k.obj --targets 2 --reps 1)
set_tests_properties(solve_throughput_smoke PROPERTIES LABELS "bench;smoke")

# Exact-solver calls of a render (caustics-render --record-solves), replayed and timed on
# one thread per chain, found / none (issue 10). Smoke test: record a tiny render, replay.
add_executable(caustics-solve-bench solve_bench.cpp)
target_link_libraries(caustics-solve-bench PRIVATE caustics_common caustics_warnings)
add_test(NAME solve_bench_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/solve_bench_smoke.sh $<TARGET_FILE:caustics-render>
          $<TARGET_FILE:caustics-solve-bench> ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(solve_bench_smoke PROPERTIES LABELS "bench;smoke")

# The fast exact solver against the rigorous interval search (issue 10): random lookups
# on meshes (10^5 each by default) or recorded solves; exit 1 on any difference. Smoke
# test: a few lookups on one mesh (the unit test SolverComparison.* covers every mesh).
add_executable(caustics-solve-compare solve_compare_bench.cpp)
target_link_libraries(caustics-solve-compare PRIVATE caustics_test_support caustics_warnings)
add_test(NAME solve_compare_smoke
  COMMAND caustics-solve-compare --lookups 50 ${CAUSTICS_TEST_MESHES_DIR}/pool4k.obj)
set_tests_properties(solve_compare_smoke PROPERTIES LABELS "bench;smoke")

# Error of a render against a reference (relMSE), used by accuracy_time.py.
add_executable(caustics-imgdiff imgdiff.cpp)
target_link_libraries(caustics-imgdiff PRIVATE caustics_image caustics_warnings)

# Table-fetch load test of the cache service: N concurrent worker clients on loopback
# (throughput, bytes per entry in memory / serialized / on the wire).
add_executable(caustics-fetch-bench fetch_bench.cpp)
target_link_libraries(caustics-fetch-bench PRIVATE caustics_net_embedded caustics_warnings)
# Smoke test: 4 clients on a tiny scene complete with valid tables (no timing asserted).
add_test(NAME fetch_bench_smoke
  COMMAND caustics-fetch-bench ${PROJECT_SOURCE_DIR}/tests/bench/scenes/plane1k_coarse.json
          --clients 4 --threads 2)
set_tests_properties(fetch_bench_smoke PROPERTIES LABELS "bench;smoke")

# Smoke test of the accuracy-vs-time harness (issue 6): every stage once on a tiny scene;
# it checks that the harness and its plots work, not timings.
add_test(NAME accuracy_time_smoke
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_time.py --quick
          --build ${PROJECT_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/perf-smoke
          --meshes ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(accuracy_time_smoke PROPERTIES LABELS "bench;smoke")

# Two-bounce pair pruning (issue 12): candidate_pairs on a glass mesh in the Slab set-up,
# pairs per stage and CPU seconds. Smoke test: one repetition on slab.obj.
add_executable(caustics-pair-bench pair_bench.cpp)
target_link_libraries(caustics-pair-bench PRIVATE caustics_common caustics_warnings)
add_test(NAME pair_bench_smoke
  COMMAND caustics-pair-bench ${CAUSTICS_TEST_MESHES_DIR}/slab.obj --reps 1)
set_tests_properties(pair_bench_smoke PROPERTIES LABELS "bench;smoke")

# CPU time of bound_pair (two-bounce bounds) per candidate pair of a glass mesh in the
# Slab set-up (docs/PERFORMANCE.md "Two-bounce bounds"). Smoke test: a few pairs.
add_executable(caustics-pair-bound-bench pair_bound_bench.cpp)
target_link_libraries(caustics-pair-bound-bench PRIVATE caustics_common caustics_warnings)
add_test(NAME pair_bound_bench_smoke
  COMMAND caustics-pair-bound-bench ${CAUSTICS_TEST_MESHES_DIR}/slab.obj --pairs 20)
set_tests_properties(pair_bound_bench_smoke PROPERTIES LABELS "bench;smoke")

# Time per two-vertex solve (solve_two_vertex_paths, TT) on a glass mesh's triangle pairs
# (issue 12). Smoke test: a few targets on slab.obj; exit 1 if a traced path is not found.
add_executable(caustics-two-vertex-bench two_vertex_bench.cpp)
target_link_libraries(caustics-two-vertex-bench PRIVATE caustics_test_support caustics_warnings)
add_test(NAME two_vertex_bench_smoke
  COMMAND caustics-two-vertex-bench ${CAUSTICS_TEST_MESHES_DIR}/slab.obj --targets 5 --reps 1)
set_tests_properties(two_vertex_bench_smoke PROPERTIES LABELS "bench;smoke")
