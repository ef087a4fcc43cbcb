# An outside project: it links the installed laxray (cmake --install), defines its own search
# policy and runs Table I with it beside DAR (table1_nearest_first), and steps the simulator
# alone (env_loop, laxray::engine only), and runs the perceptions on one observation (perceive).
# Configure with
#   cmake -S examples/cpp_policy -B /tmp/cpp_policy -DCMAKE_PREFIX_PATH=<laxray's install prefix>
cmake_minimum_required(VERSION 3.18)
project(nearest_first_policy LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(laxray 0.1 REQUIRED)
# the strict warnings a user's project may use: laxray's headers must not trip them
set(strict -Wall -Wextra -Wpedantic -Wshadow -Werror)
add_executable(table1_nearest_first main.cpp)
target_link_libraries(table1_nearest_first PRIVATE laxray::laxray)
target_compile_options(table1_nearest_first PRIVATE ${strict})
# the perceptions on one observation: the oracle, the installed FCN (io/fcn_model_card.hpp loads
# it; laxray::io brings the perception layer) and a controlled error over the oracle's
add_executable(perceive perceive.cpp)
target_link_libraries(perceive PRIVATE laxray::io)
target_compile_definitions(perceive PRIVATE LAXRAY_MODELS_DIR="${laxray_MODELS_DIR}")
target_compile_options(perceive PRIVATE ${strict})
# the simulator alone: laxray::engine and its headers only
add_executable(env_loop env_loop.cpp)
target_link_libraries(env_loop PRIVATE laxray::engine)
target_compile_options(env_loop PRIVATE ${strict})
