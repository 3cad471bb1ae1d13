// The one accessor decoder every consumer goes through (cgltf_accessor_unpack_floats is the
// model): it bounds-checks the accessor against its buffer view and the view against its
// buffer, honours byteStride and matrix column padding, applies `normalized` (glTF's
// int-to-float equations, KHR_mesh_quantization types included) and sparse substitution (a
// sparse accessor without bufferView starts from zeros), and refuses NaN and infinities.
#pragma once

#include <cstdint>

#include "convert.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::gltf {

// Accessor types a use accepts, as a bit mask.
enum AccessorType : std::uint32_t {
    kScalar = 1u << 0,
    kVec2 = 1u << 1,
    kVec3 = 1u << 2,
    kVec4 = 1u << 3,
    kMat2 = 1u << 4,
    kMat3 = 1u << 5,
    kMat4 = 1u << 6,
};

enum class ComponentRule : std::uint8_t {
    any,               // any glTF component type, `normalized` applied
    unsigned_integer,  // unsigned byte, short or int, not normalized (indices, joints)
    floating,          // float only (times, inverse bind matrices)
    color,             // float, or unsigned byte or short normalized (COLOR_n)
};

struct AccessorUse {
    const char* semantic;  // for messages, e.g. "POSITION"
    std::uint32_t types;
    ComponentRule components = ComponentRule::any;
};

template <class T>
struct Unpacked {
    Vector<T> values;  // count * components, matrices column by column
    std::uint32_t count = 0;
    std::uint32_t components = 0;
};

// T is float or std::uint32_t (the latter only for ComponentRule::unsigned_integer).
template <class T>
Status unpack_accessor(const Context& context, int index, const AccessorUse& use, Unpacked<T>& out);

}  // namespace latticeskin::gltf
