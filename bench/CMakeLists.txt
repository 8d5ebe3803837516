# Benchmarks (STYLE.md: timing figures live here, reported against in-process baselines).
# One explicit block per benchmark; each helper edits only its own lines.

# Room segmentation on the IPA benchmark (helper "rooms").
add_executable(reasonnavi_bench_ipa ipa_segmentation.cpp)
target_link_libraries(reasonnavi_bench_ipa PRIVATE reasonnavi::preprocess ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json CLI11::CLI11)
get_filename_component(REASONNAVI_BENCH_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
target_compile_definitions(reasonnavi_bench_ipa PRIVATE
                           REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
reasonnavi_target_options(reasonnavi_bench_ipa)

# Poisson-disk nodes vs dart throwing (helper "nodes").
add_executable(reasonnavi_bench_poisson poisson_nodes.cpp)
target_link_libraries(reasonnavi_bench_poisson PRIVATE reasonnavi::preprocess ${OpenCV_LIBS})
reasonnavi_target_options(reasonnavi_bench_poisson)

# Whole `reasonnavi preprocess` (load .. bundle written) time and peak memory on every shared
# map, against a distance-transform + watershed baseline (helper "speed").
add_executable(reasonnavi_bench_preprocess preprocess_whole.cpp)
target_link_libraries(reasonnavi_bench_preprocess PRIVATE reasonnavi::preprocess reasonnavi::cache
                      ${OpenCV_LIBS} nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_compile_definitions(reasonnavi_bench_preprocess PRIVATE
                           REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
reasonnavi_target_options(reasonnavi_bench_preprocess)

# Executor per-step compute breakdown (helper "executor").
add_executable(reasonnavi_bench_executor executor_step.cpp)
target_link_libraries(reasonnavi_bench_executor PRIVATE reasonnavi::executor benchmark::benchmark)
target_include_directories(reasonnavi_bench_executor PRIVATE ${PROJECT_SOURCE_DIR}/tests/fakes)
reasonnavi_target_options(reasonnavi_bench_executor)

# Decision-cache lookup vs full scan / open-per-lookup baselines (helper "cache").
add_executable(reasonnavi_bench_cache cache_lookup_benchmark.cpp)
target_link_libraries(reasonnavi_bench_cache PRIVATE reasonnavi::cache benchmark::benchmark
                      SQLite::SQLite3)
reasonnavi_target_options(reasonnavi_bench_cache)

# Executor ObjectNav figures in the evaluation world (helper "executor").
add_executable(reasonnavi_bench_executor_eval executor_eval.cpp)
target_link_libraries(reasonnavi_bench_executor_eval PRIVATE reasonnavi::deploy CLI11::CLI11 ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json)
target_compile_definitions(reasonnavi_bench_executor_eval PRIVATE
                           REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
reasonnavi_target_options(reasonnavi_bench_executor_eval)

# Reasoning: per-call overhead, cached lookups; calls per goal and --jobs throughput (helper "reasoning").
add_executable(reasonnavi_bench_reasoning_overhead reasoning_overhead.cpp)
target_link_libraries(reasonnavi_bench_reasoning_overhead PRIVATE reasonnavi::reasoning benchmark::benchmark)
target_include_directories(reasonnavi_bench_reasoning_overhead PRIVATE ${PROJECT_SOURCE_DIR}/tests/reasoning)
reasonnavi_target_options(reasonnavi_bench_reasoning_overhead)
add_executable(reasonnavi_bench_reasoning_batch reasoning_batch.cpp)
target_link_libraries(reasonnavi_bench_reasoning_batch PRIVATE reasonnavi::reasoning PkgConfig::HTTPLIB
                      nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(reasonnavi_bench_reasoning_batch PRIVATE ${PROJECT_SOURCE_DIR}/tests/reasoning)
reasonnavi_target_options(reasonnavi_bench_reasoning_batch)

# Simulator step time, oracle-path episodes/s, grid shortest path vs plain Dijkstra (helper "sim").
add_executable(reasonnavi_bench_sim sim_benchmarks.cpp)
target_link_libraries(reasonnavi_bench_sim PRIVATE reasonnavi::sim benchmark::benchmark)
target_compile_definitions(reasonnavi_bench_sim PRIVATE
                           REASONNAVI_DEFAULT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
reasonnavi_target_options(reasonnavi_bench_sim)

# Room-segmentation scores on the user's path: runs the reasonnavi binary (preprocess, export,
# inspect) on the shared maps and scores rooms.png; --cli points it at another binary
# (helper "roomscores").
add_executable(reasonnavi_bench_rooms room_scores.cpp)
target_link_libraries(reasonnavi_bench_rooms PRIVATE reasonnavi::core ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
add_dependencies(reasonnavi_bench_rooms reasonnavi)
target_compile_definitions(reasonnavi_bench_rooms PRIVATE
                           REASONNAVI_BENCH_ROOMS_CLI="$<TARGET_FILE:reasonnavi>"
                           REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
reasonnavi_target_options(reasonnavi_bench_rooms)

# Depth-mode segmenter: mask IoU against the sim's instance masks, SR/SPL with gt vs depth masks
# (helper "seg15", issue 15).
add_executable(reasonnavi_bench_segmenter segmenter_iou.cpp)
target_link_libraries(reasonnavi_bench_segmenter PRIVATE reasonnavi::deploy CLI11::CLI11
                      nlohmann_json::nlohmann_json)
reasonnavi_target_options(reasonnavi_bench_segmenter)
