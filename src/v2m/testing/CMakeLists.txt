# Shared test helpers (temporary folders, random cameras, data lookup) + gtest main.
add_library(v2m_testing STATIC testing.cc)
target_include_directories(v2m_testing PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(v2m_testing PUBLIC GTest::gtest GTest::gtest_main Eigen3::Eigen PRIVATE spdlog::spdlog)
target_compile_definitions(v2m_testing PRIVATE V2M_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                V2M_BINARY_DIR="${PROJECT_BINARY_DIR}")
