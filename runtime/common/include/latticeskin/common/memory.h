// Where the library's heap memory comes from. Every allocation of the runtime (its containers,
// the objects it creates) goes through latticeskin_allocate / latticeskin_deallocate.
//
// Replacing them. They are replaceable at link time, like the global operator new: a program
// that defines both functions (extern "C", these signatures) gets its definitions everywhere,
// in static and shared builds alike; otherwise the library's defaults use ::operator new and
// ::operator delete. Link-time replacement keeps the library free of global state (nothing to
// set before the first call, nothing to race on between threads), and it cannot change while
// memory from the previous functions is still alive.
//
// The contract of a replacement: allocate returns memory of at least `size` bytes aligned to
// `alignment` (a power of two; size > 0), or nullptr when it has none, and the library then
// stops the program with a message (it is built without exceptions); deallocate receives the
// pointer with the size and alignment it was allocated with. Both may be called from any
// thread at once (instances update on different threads); the library never calls them during
// a frame in steady state.
//
// What does not go through them: failure messages (Status strings, std::allocator: the error
// path only), and the third-party code of the offline library and the importers (Eigen,
// tinygltf, the JSON parser), which allocate on their own. The runtime's own containers are
// latticeskin::Vector; the offline library builds them too.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

extern "C" {
void* latticeskin_allocate(std::size_t size, std::size_t alignment);
void latticeskin_deallocate(void* pointer, std::size_t size, std::size_t alignment);
}

namespace latticeskin {

namespace detail {
// latticeskin_allocate, or the program stops with a message where it returns nullptr.
void* allocate(std::size_t size, std::size_t alignment);
}  // namespace detail

// A stateless standard allocator over latticeskin_allocate, its blocks aligned to at least
// `Alignment` bytes (a power of two) and alignof(T): every instance is equal, so containers
// move, swap and compare as with std::allocator.
template <class T, std::size_t Alignment = 1>
struct Allocator {
    static_assert((Alignment & (Alignment - 1)) == 0);
    using value_type = T;
    template <class U>
    struct rebind {
        using other = Allocator<U, Alignment>;
    };

    Allocator() = default;
    template <class U>
    constexpr Allocator(const Allocator<U, Alignment>&) noexcept {}

    T* allocate(std::size_t n) {
        return static_cast<T*>(detail::allocate(n * sizeof(T), alignment()));
    }
    void deallocate(T* pointer, std::size_t n) noexcept {
        latticeskin_deallocate(pointer, n * sizeof(T), alignment());
    }

    template <class U>
    friend constexpr bool operator==(const Allocator&, const Allocator<U, Alignment>&) noexcept {
        return true;
    }

private:
    static constexpr std::size_t alignment() {
        return Alignment > alignof(T) ? Alignment : alignof(T);
    }
};

// Alignment for arrays that 256-bit kernels read in 32-byte pieces (matrices): one cache line,
// so that no load straddles two lines (measured: 14% of RiggedFigure's frame without refinement,
// in the control-point skinning).
inline constexpr std::size_t cache_line = 64;

template <class T, std::size_t Alignment = 1>
using Vector = std::vector<T, Allocator<T, Alignment>>;
// Names in the runtime's data (joints, clips, meshes): compare with and convert to
// std::string_view; std::string(name) makes a std::string.
using String = std::basic_string<char, std::char_traits<char>, Allocator<char>>;

// Deletes what new_unique made: the object's destructor (virtual where T's is), then its
// memory with the size and alignment it was allocated with, which a UniquePtr<Base> keeps from
// the UniquePtr<Derived> it came from. An adopted object (see adopt) came from `new`, and goes
// with `delete`.
template <class T>
struct Delete {
    std::size_t size;
    std::size_t alignment;
    bool adopted = false;

    // Defined, not defaulted: T may still be incomplete where a UniquePtr<T> is declared.
    constexpr Delete() noexcept : size(sizeof(T)), alignment(alignof(T)) {}
    template <class U, class = std::enable_if_t<std::is_convertible_v<U*, T*>>>
    constexpr Delete(const Delete<U>& other) noexcept
        : size(other.size), alignment(other.alignment), adopted(other.adopted) {}
    void operator()(T* pointer) const noexcept {
        static_assert(!std::is_polymorphic_v<T> || std::has_virtual_destructor_v<T>);
        if (adopted) {
            delete pointer;
            return;
        }
        void* memory = const_cast<void*>(most_derived(pointer));
        pointer->~T();
        latticeskin_deallocate(memory, size, alignment);
    }

private:
    static const void* most_derived(const T* pointer) {
        if constexpr (std::is_polymorphic_v<T>) {
            return dynamic_cast<const void*>(pointer);
        } else {
            return pointer;
        }
    }
};

template <class T>
using UniquePtr = std::unique_ptr<T, Delete<T>>;

// A T in memory from latticeskin_allocate, owned by a UniquePtr<T>.
template <class T, class... Args>
UniquePtr<T> new_unique(Args&&... args) {
    void* memory = detail::allocate(sizeof(T), alignof(T));
    return UniquePtr<T>(::new (memory) T(std::forward<Args>(args)...));
}

// An object the caller made with `new` (a std::unique_ptr), held as a UniquePtr: the caller's
// allocation, freed with `delete` as it would have been.
template <class T>
UniquePtr<T> adopt(std::unique_ptr<T> object) {
    Delete<T> deleter;
    deleter.adopted = true;
    return UniquePtr<T>(object.release(), deleter);
}

// A shared T whose object and control block are one allocation from latticeskin_allocate.
template <class T, class... Args>
std::shared_ptr<T> new_shared(Args&&... args) {
    return std::allocate_shared<T>(Allocator<T>(), std::forward<Args>(args)...);
}

}  // namespace latticeskin
