#include "latticeskin/common/memory.h"

#include <cstdio>
#include <cstdlib>

// The defaults, replaced by a program's own definitions (see memory.h): weak, so that a strong
// definition anywhere in the program wins at link time.
extern "C" __attribute__((weak)) void* latticeskin_allocate(std::size_t size,
                                                            std::size_t alignment) {
    if (alignment <= __STDCPP_DEFAULT_NEW_ALIGNMENT__) return ::operator new(size, std::nothrow);
    return ::operator new(size, std::align_val_t(alignment), std::nothrow);
}

// Unsized: clang does not declare the sized operator delete without -fsized-deallocation.
extern "C" __attribute__((weak)) void latticeskin_deallocate(void* pointer, std::size_t,
                                                             std::size_t alignment) {
    if (alignment <= __STDCPP_DEFAULT_NEW_ALIGNMENT__) {
        ::operator delete(pointer);
    } else {
        ::operator delete(pointer, std::align_val_t(alignment));
    }
}

namespace latticeskin::detail {

void* allocate(std::size_t size, std::size_t alignment) {
    void* memory = latticeskin_allocate(size, alignment);
    if (memory == nullptr) {
        std::fprintf(stderr, "latticeskin: out of memory (%zu bytes, aligned to %zu)\n", size,
                     alignment);
        std::abort();
    }
    return memory;
}

}  // namespace latticeskin::detail
