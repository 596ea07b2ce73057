# An outside project using the installed robosched package: only the event engine
# (no OMPL, FCL, Bullet or MPI needed). Build it with
#   cmake -S experiments/examples/api -B build-api -DCMAKE_PREFIX_PATH=<robosched prefix>
#   cmake --build build-api && build-api/robosched_api_example experiments/scenarios/paper_setting1.yaml
cmake_minimum_required(VERSION 3.22)
project(robosched_api_example LANGUAGES CXX)

find_package(robosched 0.1 REQUIRED COMPONENTS scheduler sim)

add_executable(robosched_api_example main.cpp)
target_compile_features(robosched_api_example PRIVATE cxx_std_20)
target_link_libraries(robosched_api_example PRIVATE robosched::sim)
