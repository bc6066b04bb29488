add_library(tipflow_catch_main STATIC catch_main.cpp)
target_link_libraries(tipflow_catch_main PUBLIC Catch2::Catch2)
