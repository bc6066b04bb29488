add_library(tipflow_catch_main STATIC catch_main.cpp)
target_link_libraries(tipflow_catch_main PUBLIC Catch2::Catch2)
# Test-support headers (tipflow/testing/...) for every test executable.
target_include_directories(tipflow_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
