# The installed package and its tools as a firmware project uses them (package_tests.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/package_tests.cmake)
sqhoi_add_package_tests()
