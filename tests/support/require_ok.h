// Unwrapping a Result that a test cannot go on without.
#pragma once

#include <utility>

#include <doctest/doctest.h>

#include "latticeskin/common/status.h"

namespace latticeskin::test {

// The value; fails the test case with the Result's message when there is none.
template <class T>
T require_ok(Result<T> result) {
    REQUIRE_MESSAGE(result.ok(), result.status().message());
    return std::move(result).value();
}

}  // namespace latticeskin::test
