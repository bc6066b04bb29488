# tipflow_estimator: MAP 3D tool-tip estimation in the hand frame (paper §3.2, eq 1-2).
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(TIPFLOW_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(TIPFLOW_NLOPT_TARGET NLopt::nlopt)
endif()

add_library(tipflow_estimator STATIC
  src/prior.cpp
  src/cost_model.cpp
  src/initialisation.cpp
  src/search.cpp
  src/validate.cpp
  src/estimator.cpp
  src/projection.cpp
  src/online.cpp)
target_include_directories(tipflow_estimator PUBLIC include PRIVATE src)
target_link_libraries(tipflow_estimator PUBLIC Eigen3::Eigen PRIVATE ${TIPFLOW_NLOPT_TARGET})

tipflow_add_test(NAME tipflow_estimator_tests
  SOURCES test/synthetic.cpp test/test_estimator.cpp test/test_multi.cpp test/test_online.cpp
          test/test_prior.cpp
  LIBS tipflow_estimator)
target_include_directories(tipflow_estimator_tests PRIVATE src test)

add_executable(tipflow_estimator_bench_estimator bench/estimator_bench.cpp test/synthetic.cpp)
target_include_directories(tipflow_estimator_bench_estimator PRIVATE test)
target_link_libraries(tipflow_estimator_bench_estimator PRIVATE tipflow_estimator)
set_target_properties(tipflow_estimator_bench_estimator PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
