file(GLOB rmxctl_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rmxctl/*.cc)
if(rmxctl_srcs)
  add_executable(rmxctl ${rmxctl_srcs})
  target_include_directories(rmxctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(rmxctl PRIVATE rmx_net rmx_features rmx_core rmx_progress CLI11::CLI11)
endif()

# Labelled CSV from the simulated world, for rmxctl ingest / eval and the demo.
add_executable(rmx-sim rmxsim/main.cc)
target_link_libraries(rmx-sim PRIVATE rmx_sim rmx_core CLI11::CLI11)

# Progress display for long runs (seed k of n, elapsed, time left): reproductions and benchmarks.
add_library(rmx_progress STATIC common/progress.cc)
target_include_directories(rmx_progress PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rmx_progress PRIVATE nlohmann_json::nlohmann_json)

# Summaries, t tests and the JSON file of every figure of a reproduction (docs/results/<name>.json).
add_library(rmx_results STATIC common/results.cc)
target_include_directories(rmx_results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rmx_results PUBLIC rmx_core nlohmann_json::nlohmann_json)

# Labelled image sets (digits from opencv-doc, synthetic colour objects) for the chained-learning tools.
add_executable(rmx-images rmximages/main.cc)
target_link_libraries(rmx-images PRIVATE ${OpenCV_LIBS} CLI11::CLI11)
target_include_directories(rmx-images PRIVATE ${OpenCV_INCLUDE_DIRS})

# Shared by the reproduction and benchmark tools: drive a team of real rmxd processes.
add_library(rmx_team STATIC common/team.cc common/synthetic_model.cc)
target_include_directories(rmx_team PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rmx_team PUBLIC rmx_net rmx_core rmx_progress)

# Shared by rmx-inject and rmx-revoke: publish once a given robot has announced itself.
add_library(rmx_announce_waiter STATIC common/announce_waiter.cc)
target_include_directories(rmx_announce_waiter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rmx_announce_waiter PUBLIC rmx_net)

# The team CA's revocation lists, signed and published (docs/security.md).
add_executable(rmx-revoke rmxrevoke/main.cc)
target_link_libraries(rmx-revoke PRIVATE rmx_announce_waiter rmx_net rmx_core CLI11::CLI11)

# Test utility: publishes valid or deliberately broken models of any size (integration tests, rmx-bench).
add_executable(rmx-inject rmxinject/main.cc)
target_link_libraries(rmx-inject PRIVATE rmx_announce_waiter rmx_team rmx_sync rmx_net rmx_learn rmx_core CLI11::CLI11)

# Benchmarks: real rmxd processes on loopback next to ddsperf, and the learner kernels (rmx-bench --help).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
if(bench_srcs)
  add_executable(rmx-bench ${bench_srcs})
  target_include_directories(rmx-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Printed with every run, so that figures say which instruction set they were measured with.
  target_compile_definitions(rmx-bench PRIVATE RMX_ARCH_NAME="$<IF:$<BOOL:${RMX_ARCH}>,-march=${RMX_ARCH},portable default>")
  # opencv_dnn: the library beside the traversability nets (bench/cost_nets.h).
  target_link_libraries(rmx-bench PRIVATE rmx_team rmx_learn rmx_sim rmx_transfer rmx_store rmx_core opencv_dnn CLI11::CLI11)
  add_dependencies(rmx-bench rmxd rmx-inject)
  # The gRPC push beside rmx (bench/grpc): a program of its own, built only when Debian's gRPC and
  # protobuf development packages are there; rmx-bench says so when it is missing. Nothing else links gRPC.
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(RMX_GRPC QUIET IMPORTED_TARGET grpc++ protobuf)
  endif()
  find_program(RMX_PROTOC protoc)
  find_program(RMX_GRPC_CPP_PLUGIN grpc_cpp_plugin)
  # Not in sanitizer builds: Debian's gRPC is not built for them (LeakSanitizer reports its globals),
  # and CI's ASan job would compile it for nothing.
  if(RMX_ASAN OR RMX_TSAN)
    message(STATUS "rmx-bench: sanitizer build, no rmx-grpc-bench")
  elseif(RMX_GRPC_FOUND AND RMX_PROTOC AND RMX_GRPC_CPP_PLUGIN)
    add_subdirectory(bench/grpc)
    add_dependencies(rmx-bench rmx-grpc-bench)
    message(STATUS "rmx-bench: gRPC ${RMX_GRPC_grpc++_VERSION} found, building rmx-grpc-bench")
  else()
    message(STATUS "rmx-bench: no gRPC (libgrpc++-dev, protobuf-compiler-grpc, libprotobuf-dev): "
                   "its transfer section runs without the gRPC comparison")
  endif()
endif()

# Reproductions of the papers: tools/repro/<name>/*.cc, each a program linked with the team driver.
file(GLOB repro_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/repro/*)
foreach(dir ${repro_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cc)
    if(srcs)
      add_executable(repro-${name} ${srcs})
      target_link_libraries(repro-${name} PRIVATE rmx_team rmx_results rmx_sim rmx_learn rmx_core CLI11::CLI11)
      add_dependencies(repro-${name} rmxd)
    endif()
  endif()
endforeach()

# Soak: a team of daemons exchanging models and memberships for a while; memory, CPU, lost versions.
add_executable(rmx-soak soak/main.cc)
target_link_libraries(rmx-soak PRIVATE rmx_team rmx_core CLI11::CLI11)
add_dependencies(rmx-soak rmxd)

# The team dashboard and /metrics (tools/rmxweb, docs/operator-guide.md#dashboard-and-metrics).
if(RMX_WEB)
  add_subdirectory(rmxweb)
endif()
