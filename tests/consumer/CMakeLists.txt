# A downstream project that wants the planner alone: it finds hedge's core component and links
# hedge::core, nothing else (no yaml-cpp, no Cairo). Built by tests/consumer_test.sh against an
# installed hedge.
cmake_minimum_required(VERSION 3.20)
project(hedge_consumer LANGUAGES CXX)
find_package(hedge 0.1 REQUIRED COMPONENTS core)
if(TARGET hedge::render OR TARGET hedge::io)
  message(FATAL_ERROR "find_package(hedge COMPONENTS core) loaded more than hedge::core")
endif()
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE hedge::core)
