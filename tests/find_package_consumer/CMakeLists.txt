# A project outside motionedit that uses its installed client SDK.
cmake_minimum_required(VERSION 3.20)
project(motionedit_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(motionedit REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE motionedit::client)
