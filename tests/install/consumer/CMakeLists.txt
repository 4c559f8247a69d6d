# A project outside cdcsynth that finds the installed package and calls the analysis.
cmake_minimum_required(VERSION 3.20)
project(cdcsynth_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cdcsynth 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE cdcsynth::cdcsynth)
