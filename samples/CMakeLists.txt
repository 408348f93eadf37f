# The sample program, built against an installed hdtrack:
#   cmake -S samples -B build-sample -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build build-sample
cmake_minimum_required(VERSION 3.25)
project(hdtrack_sample LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hdtrack 0.1 REQUIRED)
add_executable(track_frames track_frames.cpp)
target_link_libraries(track_frames PRIVATE hdtrack::pipeline)
