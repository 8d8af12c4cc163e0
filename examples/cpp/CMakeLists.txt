# A controller of one's own, built against an installed shoal:
#   cmake --install build --prefix P          (in shoal's tree)
#   cmake -S examples/cpp -B b -G Ninja -DCMAKE_PREFIX_PATH=P && cmake --build b
cmake_minimum_required(VERSION 3.25)
project(my_controller LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(shoal REQUIRED)

add_executable(my_controller my_controller.cc)
# shoal::controller brings shoal::common (shoal::Bus, the message types, the scenario loader).
target_link_libraries(my_controller PRIVATE shoal::controller)
