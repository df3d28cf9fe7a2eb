// ARABESQUE_TEST_ASAN is 1 in an AddressSanitizer build, from GCC (__SANITIZE_ADDRESS__) or
// clang (__has_feature(address_sanitizer)), else 0.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define ARABESQUE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ARABESQUE_TEST_ASAN 1
#endif
#endif
#ifndef ARABESQUE_TEST_ASAN
#define ARABESQUE_TEST_ASAN 0
#endif
