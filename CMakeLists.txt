cmake_minimum_required(VERSION 3.20)
project(seqspa LANGUAGES CXX VERSION 0.1.0)

# One build: the C++ library, the _core extension, the ctest suite and the micro-benchmarks.
option(SEQSPA_BUILD_TESTS "Build the GoogleTest suite (ctest)" OFF)
option(SEQSPA_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" OFF)
option(SEQSPA_BUILD_PYTHON "Build the pybind11 extension seqspa._core" ON)
option(SEQSPA_SANITIZE "Build seqspa_core and seqspa_tests with AddressSanitizer + UBSan (make test-sanitize)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Pinocchio and coal come from their PyPI wheels (cmeel prefix); see BUILD_NOTES.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND ${Python_EXECUTABLE} -m cmeel cmake
  OUTPUT_VARIABLE SEQSPA_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _cmeel_rc)
if(NOT _cmeel_rc EQUAL 0)
  message(FATAL_ERROR "seqspa: 'python -m cmeel cmake' failed: install the PyPI packages cmeel, pin, coal")
endif()
list(APPEND CMAKE_PREFIX_PATH ${SEQSPA_CMEEL_PREFIX})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(pinocchio REQUIRED)
find_package(coal REQUIRED)
find_package(Threads REQUIRED)

add_library(seqspa_core STATIC
  cpp/src/types.cpp
  cpp/src/robot_model.cpp
  cpp/src/ik.cpp
  cpp/src/obb.cpp
  cpp/src/collision_model.cpp
  cpp/src/self_collision.cpp
  cpp/src/pair_gap_table.cpp
  cpp/src/body_motion.cpp
  cpp/src/obstacles.cpp
  cpp/src/bspline.cpp
  cpp/src/min_jerk.cpp
  cpp/src/costs.cpp
  cpp/src/gradient_field.cpp
  cpp/src/trajectory_cost.cpp
  cpp/src/lbfgs.cpp
  cpp/src/intersection.cpp
  cpp/src/grasp_stages.cpp
  cpp/src/pregrasp_boxes.cpp
  cpp/src/planner.cpp
  cpp/src/planner_checks.cpp
  cpp/src/planner_guesses.cpp
  cpp/src/planner_settings.cpp
  cpp/src/rrt_connect.cpp
  cpp/src/dense_qp.cpp
  cpp/src/observation_gate.cpp
  cpp/src/bezier_predictor.cpp
  cpp/src/multi_model_predictor.cpp)
target_include_directories(seqspa_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(seqspa_core PUBLIC pinocchio::pinocchio coal::coal Eigen3::Eigen Threads::Threads)
target_compile_options(seqspa_core PRIVATE -Wall -Wextra)
if(SEQSPA_SANITIZE)
  # PUBLIC: everything linking seqspa_core (the ctest suite) is instrumented and links the runtimes.
  set(SEQSPA_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(seqspa_core PUBLIC ${SEQSPA_SANITIZE_FLAGS})
  target_link_options(seqspa_core PUBLIC ${SEQSPA_SANITIZE_FLAGS})
  # Under ASan Eigen switches to its own aligned malloc (offset byte before each block), but the
  # prebuilt Pinocchio/coal libraries use plain malloc: blocks they allocate and we free (e.g. in
  # ~Model) would be misread. glibc's and ASan's malloc are 16-byte aligned, as Eigen assumes here.
  target_compile_definitions(seqspa_core PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
  if(SEQSPA_BUILD_PYTHON)
    message(WARNING "seqspa: SEQSPA_SANITIZE with SEQSPA_BUILD_PYTHON: _core then needs the ASan runtime preloaded")
  endif()
endif()

set(SEQSPA_RPATH "${SEQSPA_CMEEL_PREFIX}/lib")

if(SEQSPA_BUILD_PYTHON)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp
    cpp/bindings/bind_robot.cpp
    cpp/bindings/bind_planning.cpp
    cpp/bindings/bind_grasping.cpp
    cpp/bindings/bind_prediction.cpp)
  target_link_libraries(_core PRIVATE seqspa_core)
  # The wheel's extension finds Pinocchio and coal in the cmeel prefix beside it.
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
  install(TARGETS _core LIBRARY DESTINATION seqspa)
  install(DIRECTORY assets/ DESTINATION seqspa/assets)
endif()

if(SEQSPA_BUILD_TESTS OR SEQSPA_BUILD_BENCH)
  # The combined UR5 + gripper URDF, composed from the example-robot-data wheel and assets/.
  set(SEQSPA_TEST_URDF ${CMAKE_BINARY_DIR}/ur5_2f85.urdf)
  execute_process(
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/seqspa/robot_description.py
            --assets ${PROJECT_SOURCE_DIR}/assets --out ${SEQSPA_TEST_URDF}
    RESULT_VARIABLE _urdf_rc)
  if(NOT _urdf_rc EQUAL 0)
    message(FATAL_ERROR "seqspa: composing the robot URDF failed (is example-robot-data installed?)")
  endif()
endif()

if(SEQSPA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_executable(seqspa_tests
    cpp/tests/test_robot_model.cpp
    cpp/tests/test_ik.cpp
    cpp/tests/test_obb.cpp
    cpp/tests/test_collision_model.cpp
    cpp/tests/test_bspline.cpp
    cpp/tests/test_min_jerk.cpp
    cpp/tests/test_obstacles.cpp
    cpp/tests/test_costs.cpp
    cpp/tests/test_gradient_field.cpp
    cpp/tests/test_lbfgs.cpp
    cpp/tests/test_planner.cpp
    cpp/tests/test_grasp_stages.cpp
    cpp/tests/test_dense_qp.cpp
    cpp/tests/test_bezier_predictor.cpp
    cpp/tests/test_multi_model_predictor.cpp
    cpp/tests/test_self_collision.cpp
    cpp/tests/test_pair_gap_table.cpp
    cpp/tests/test_rrt_connect.cpp
    cpp/tests/test_planner_sampled_guess.cpp
    cpp/tests/test_planner_hull_gap.cpp)
  target_link_libraries(seqspa_tests PRIVATE seqspa_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(seqspa_tests PRIVATE SEQSPA_TEST_URDF="${SEQSPA_TEST_URDF}")
  set_target_properties(seqspa_tests PROPERTIES BUILD_RPATH "${SEQSPA_RPATH}")
  include(GoogleTest)
  gtest_discover_tests(seqspa_tests DISCOVERY_TIMEOUT 60)
endif()

if(SEQSPA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(seqspa_bench cpp/bench/bench_kinematics.cpp)
  target_link_libraries(seqspa_bench PRIVATE seqspa_core benchmark::benchmark)
  target_compile_definitions(seqspa_bench PRIVATE SEQSPA_TEST_URDF="${SEQSPA_TEST_URDF}")
  set_target_properties(seqspa_bench PROPERTIES BUILD_RPATH "${SEQSPA_RPATH}")
endif()
