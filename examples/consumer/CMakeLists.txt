# A project that uses an installed exmo: configure with -DCMAKE_PREFIX_PATH=<exmo's prefix>.
cmake_minimum_required(VERSION 3.22)
project(exmo_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(exmo 0.1 REQUIRED)
message(STATUS "exmo ${exmo_VERSION} from ${exmo_DIR}")

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE exmo::exmo)
