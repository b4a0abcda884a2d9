# The examples README.md quotes, built by the normal build and run by the tests
# (tests/python/examples_test.py), so the README's code always compiles and works.
add_executable(aim_from_file cpp/aim_from_file.cpp)
target_link_libraries(aim_from_file PRIVATE pantilt::core pantilt::io)
