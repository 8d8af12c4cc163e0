# The examples, built against this build installed into a temporary prefix, in a robot's place.
shoal_netns_test(examples_cpp TIMEOUT 300 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cpp_example.sh
                 ${PROJECT_BINARY_DIR} ${CMAKE_COMMAND} ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})
