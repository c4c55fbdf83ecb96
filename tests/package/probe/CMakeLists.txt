# The smallest consumer of an installed sqhoi: find_package only (the package
# tests point it at an install of another architecture and expect a rejection).
cmake_minimum_required(VERSION 3.25)
project(sqhoi_probe LANGUAGES CXX)
find_package(sqhoi 0.1 REQUIRED CONFIG)
message(STATUS "sqhoi found: ${sqhoi_DIR} (${sqhoi_SYSTEM_NAME}/${sqhoi_SYSTEM_PROCESSOR})")
