# A project outside dpstream that uses its installed libraries through
# find_package(dpstream): tests/consumer/run.sh configures, builds and runs it.
cmake_minimum_required(VERSION 3.25)
project(dpstream_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)

find_package(dpstream 0.1 CONFIG REQUIRED)

# Samples a built-in model into a store in memory, reads it back, decodes every chunk.
add_executable(build_and_read build_and_read.cpp)
target_link_libraries(build_and_read PRIVATE dp::builder)

# Frames a ModelInfo from a store header: the protocol on the store, no codec.
add_executable(wire_only wire_only.cpp)
target_link_libraries(wire_only PRIVATE dp::protocol)
