# Benchmarks (STYLE.md: timing figures live here, reported against in-process baselines).
# One explicit block per benchmark; each helper edits only its own lines. A block is added only
# when the modules it links are built (REASONNAVI_MODULES).

# Room segmentation on the IPA benchmark (helper "rooms").
get_filename_component(REASONNAVI_BENCH_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
if(TARGET reasonnavi_preprocess)
  add_executable(reasonnavi_bench_ipa ipa_segmentation.cpp)
  target_link_libraries(reasonnavi_bench_ipa PRIVATE reasonnavi::preprocess ${OpenCV_LIBS}
                        nlohmann_json::nlohmann_json CLI11::CLI11)
  target_compile_definitions(reasonnavi_bench_ipa PRIVATE
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
  reasonnavi_target_options(reasonnavi_bench_ipa)
endif()

# Poisson-disk nodes vs dart throwing (helper "nodes").
if(TARGET reasonnavi_preprocess)
  add_executable(reasonnavi_bench_poisson poisson_nodes.cpp)
  target_link_libraries(reasonnavi_bench_poisson PRIVATE reasonnavi::preprocess ${OpenCV_LIBS})
  reasonnavi_target_options(reasonnavi_bench_poisson)
endif()

# Whole `reasonnavi preprocess` (load .. bundle written) time and peak memory on every shared
# map, against a distance-transform + watershed baseline (helper "speed").
if(TARGET reasonnavi_preprocess AND TARGET reasonnavi_cache)
  add_executable(reasonnavi_bench_preprocess preprocess_whole.cpp)
  target_link_libraries(reasonnavi_bench_preprocess PRIVATE reasonnavi::preprocess reasonnavi::cache
                        ${OpenCV_LIBS} nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
  target_compile_definitions(reasonnavi_bench_preprocess PRIVATE
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
  reasonnavi_target_options(reasonnavi_bench_preprocess)
endif()

# Executor per-step compute breakdown (helper "executor").
if(TARGET reasonnavi_executor)
  add_executable(reasonnavi_bench_executor executor_step.cpp)
  target_link_libraries(reasonnavi_bench_executor PRIVATE reasonnavi::executor benchmark::benchmark)
  target_include_directories(reasonnavi_bench_executor PRIVATE ${PROJECT_SOURCE_DIR}/tests/fakes)
  reasonnavi_target_options(reasonnavi_bench_executor)
endif()

# Decision-cache lookup vs full scan / open-per-lookup baselines (helper "cache").
if(TARGET reasonnavi_cache)
  add_executable(reasonnavi_bench_cache cache_lookup_benchmark.cpp)
  target_link_libraries(reasonnavi_bench_cache PRIVATE reasonnavi::cache benchmark::benchmark
                        SQLite::SQLite3)
  reasonnavi_target_options(reasonnavi_bench_cache)
endif()

# Executor ObjectNav figures in the evaluation world (helper "executor").
if(TARGET reasonnavi_deploy)
  add_executable(reasonnavi_bench_executor_eval executor_eval.cpp)
  target_link_libraries(reasonnavi_bench_executor_eval PRIVATE reasonnavi::deploy CLI11::CLI11 ${OpenCV_LIBS}
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(reasonnavi_bench_executor_eval PRIVATE
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
  reasonnavi_target_options(reasonnavi_bench_executor_eval)
endif()

# Reasoning: per-call overhead, cached lookups; calls per goal and --jobs throughput (helper "reasoning").
if(TARGET reasonnavi_reasoning)
  add_executable(reasonnavi_bench_reasoning_overhead reasoning_overhead.cpp)
  target_link_libraries(reasonnavi_bench_reasoning_overhead PRIVATE reasonnavi::reasoning benchmark::benchmark)
  target_include_directories(reasonnavi_bench_reasoning_overhead PRIVATE ${PROJECT_SOURCE_DIR}/tests/reasoning)
  reasonnavi_target_options(reasonnavi_bench_reasoning_overhead)
  add_executable(reasonnavi_bench_reasoning_batch reasoning_batch.cpp)
  target_link_libraries(reasonnavi_bench_reasoning_batch PRIVATE reasonnavi::reasoning PkgConfig::HTTPLIB
                        nlohmann_json::nlohmann_json Threads::Threads)
  target_include_directories(reasonnavi_bench_reasoning_batch PRIVATE ${PROJECT_SOURCE_DIR}/tests/reasoning)
  reasonnavi_target_options(reasonnavi_bench_reasoning_batch)
endif()

# Simulator step time, oracle-path episodes/s, grid shortest path vs plain Dijkstra (helper "sim").
if(TARGET reasonnavi_sim)
  add_executable(reasonnavi_bench_sim sim_benchmarks.cpp)
  target_link_libraries(reasonnavi_bench_sim PRIVATE reasonnavi::sim benchmark::benchmark)
  target_compile_definitions(reasonnavi_bench_sim PRIVATE
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  reasonnavi_target_options(reasonnavi_bench_sim)
endif()

# Room-segmentation scores on the user's path: runs the reasonnavi binary (preprocess, export,
# inspect) on the shared maps and scores rooms.png; --cli points it at another binary
# (helper "roomscores").
if(TARGET reasonnavi)
  add_executable(reasonnavi_bench_rooms room_scores.cpp)
  target_link_libraries(reasonnavi_bench_rooms PRIVATE reasonnavi::core ${OpenCV_LIBS}
                        nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
  add_dependencies(reasonnavi_bench_rooms reasonnavi)
  target_compile_definitions(reasonnavi_bench_rooms PRIVATE
                             REASONNAVI_BENCH_ROOMS_CLI="$<TARGET_FILE:reasonnavi>"
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
  reasonnavi_target_options(reasonnavi_bench_rooms)
endif()

# Training frames for scripts/train_detector.py (issue 15; a tool, not a benchmark).
if(TARGET reasonnavi_sim)
  add_executable(reasonnavi_detector_frames detector_frames.cpp)
  target_link_libraries(reasonnavi_detector_frames PRIVATE reasonnavi::sim CLI11::CLI11
                        ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
  reasonnavi_target_options(reasonnavi_detector_frames)
endif()

# Depth-mode segmenter: mask IoU against the sim's instance masks, SR/SPL with gt vs depth masks
# (issue 15).
if(TARGET reasonnavi_deploy)
  add_executable(reasonnavi_bench_segmenter segmenter_iou.cpp)
  target_link_libraries(reasonnavi_bench_segmenter PRIVATE reasonnavi::deploy CLI11::CLI11
                        nlohmann_json::nlohmann_json)
  reasonnavi_target_options(reasonnavi_bench_segmenter)
endif()

# Global planner length and time against the 8-connected grid geodesic (helper "path13").
if(TARGET reasonnavi_executor AND TARGET reasonnavi_sim AND TARGET reasonnavi_preprocess)
  add_executable(reasonnavi_bench_planner planner_quality.cpp)
  target_link_libraries(reasonnavi_bench_planner PRIVATE reasonnavi::executor reasonnavi::sim
                        reasonnavi::preprocess CLI11::CLI11)
  target_compile_definitions(reasonnavi_bench_planner PRIVATE
                             REASONNAVI_DEFAULT_SHARED_DATA_DIR="${REASONNAVI_BENCH_SHARED_DATA}")
  reasonnavi_target_options(reasonnavi_bench_planner)
endif()
