// The translation unit that builds the tests' shared precompiled header (CMakeLists.txt,
// arabesque_test_pch); it has no code of its own.
