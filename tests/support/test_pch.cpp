// Empty: luz_test_pch (tests/CMakeLists.txt) exists only to build the test binaries' shared
// precompiled header, and CMake needs a source for that.
