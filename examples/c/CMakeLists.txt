# A downstream project: builds plan_tunnel against an installed tetherplan.
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-example
cmake_minimum_required(VERSION 3.16)
project(tetherplan_example LANGUAGES C)

find_package(tetherplan 0.1 REQUIRED)

add_executable(plan_tunnel plan_tunnel.c)
set_target_properties(plan_tunnel PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(plan_tunnel PRIVATE tetherplan::tetherplan)
