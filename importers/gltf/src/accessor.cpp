#include "accessor.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace latticeskin::gltf {

namespace {

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kUnsignedByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int kUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

const char* type_name(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        case TINYGLTF_TYPE_MAT2: return "MAT2";
        case TINYGLTF_TYPE_MAT3: return "MAT3";
        case TINYGLTF_TYPE_MAT4: return "MAT4";
    }
    return "unknown";
}

std::uint32_t type_bit(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return kScalar;
        case TINYGLTF_TYPE_VEC2: return kVec2;
        case TINYGLTF_TYPE_VEC3: return kVec3;
        case TINYGLTF_TYPE_VEC4: return kVec4;
        case TINYGLTF_TYPE_MAT2: return kMat2;
        case TINYGLTF_TYPE_MAT3: return kMat3;
        case TINYGLTF_TYPE_MAT4: return kMat4;
    }
    return 0;
}

std::string accepted_types(std::uint32_t types) {
    std::string text;
    const int all[] = {TINYGLTF_TYPE_SCALAR, TINYGLTF_TYPE_VEC2, TINYGLTF_TYPE_VEC3,
                       TINYGLTF_TYPE_VEC4,   TINYGLTF_TYPE_MAT2, TINYGLTF_TYPE_MAT3,
                       TINYGLTF_TYPE_MAT4};
    for (const int type : all) {
        if ((types & type_bit(type)) == 0) continue;
        if (!text.empty()) text += " or ";
        text += type_name(type);
    }
    return text;
}

std::uint32_t component_size(int component_type) {
    switch (component_type) {
        case kByte:
        case kUnsignedByte: return 1;
        case kShort:
        case kUnsignedShort: return 2;
        case kUnsignedInt:
        case kFloat: return 4;
    }
    return 0;
}

// Where each component of an element lies: matrices store columns, each starting 4-byte
// aligned (glTF "Data Alignment").
struct Layout {
    int component_type = 0;
    bool normalized = false;
    std::uint32_t components = 0;
    std::uint32_t rows = 0;  // components per column
    std::uint32_t component_bytes = 0;
    std::uint32_t column_stride = 0;
    std::uint32_t element_bytes = 0;

    std::uint32_t offset_of(std::uint32_t component) const {
        return (component / rows) * column_stride + (component % rows) * component_bytes;
    }
};

template <class T>
Status layout_of(const tinygltf::Accessor& accessor, const AccessorUse& use,
                 const std::string& where, Layout& layout) {
    const std::uint32_t bit = type_bit(accessor.type);
    if ((bit & use.types) == 0) {
        return invalid_data(format("%s: %s must be %s, not %s", where.c_str(), use.semantic,
                                   accepted_types(use.types).c_str(), type_name(accessor.type)));
    }
    layout.component_type = accessor.componentType;
    layout.normalized = accessor.normalized;
    layout.component_bytes = component_size(accessor.componentType);
    if (layout.component_bytes == 0) {
        return invalid_data(format("%s: componentType %d is not a glTF 2.0 component type",
                                   where.c_str(), accessor.componentType));
    }
    const bool is_float = accessor.componentType == kFloat;
    const bool is_unsigned = accessor.componentType == kUnsignedByte ||
                             accessor.componentType == kUnsignedShort ||
                             accessor.componentType == kUnsignedInt;
    if (use.components == ComponentRule::floating && !is_float) {
        return invalid_data(format("%s: %s must have float components, not componentType %d",
                                   where.c_str(), use.semantic, accessor.componentType));
    }
    if (use.components == ComponentRule::color && !is_float &&
        !(accessor.normalized &&
          (accessor.componentType == kUnsignedByte || accessor.componentType == kUnsignedShort))) {
        return invalid_data(format(
            "%s: %s must be float, or unsigned byte or short normalized, not componentType %d%s",
            where.c_str(), use.semantic, accessor.componentType,
            accessor.normalized ? " normalized" : ""));
    }
    const bool integers_wanted =
        use.components == ComponentRule::unsigned_integer || std::is_integral_v<T>;
    if (integers_wanted && (!is_unsigned || accessor.normalized)) {
        return invalid_data(format("%s: %s must be unsigned integers, not componentType %d%s",
                                   where.c_str(), use.semantic, accessor.componentType,
                                   accessor.normalized ? " normalized" : ""));
    }
    if (accessor.normalized && (is_float || accessor.componentType == kUnsignedInt)) {
        return invalid_data(format("%s: normalized is set on componentType %d", where.c_str(),
                                   accessor.componentType));
    }
    const bool matrix = (bit & (kMat2 | kMat3 | kMat4)) != 0;
    const std::uint32_t columns = bit == kMat2 ? 2 : bit == kMat3 ? 3 : bit == kMat4 ? 4 : 1;
    layout.components =
        std::uint32_t(tinygltf::GetNumComponentsInType(std::uint32_t(accessor.type)));
    layout.rows = layout.components / columns;
    const std::uint32_t column_bytes = layout.rows * layout.component_bytes;
    layout.column_stride = matrix ? (column_bytes + 3) & ~3u : column_bytes;
    layout.element_bytes = columns * layout.column_stride;
    return {};
}

template <class Raw>
Raw load(const std::uint8_t* at) {
    Raw raw;
    std::memcpy(&raw, at, sizeof(raw));
    return raw;
}

// One component as T, with glTF's normalisation equations.
template <class T>
T decode_component(const std::uint8_t* at, const Layout& layout) {
    if constexpr (std::is_integral_v<T>) {
        switch (layout.component_type) {
            case kUnsignedByte: return load<std::uint8_t>(at);
            case kUnsignedShort: return load<std::uint16_t>(at);
            default: return load<std::uint32_t>(at);
        }
    } else {
        const bool n = layout.normalized;
        switch (layout.component_type) {
            case kByte: {
                const float c = load<std::int8_t>(at);
                return n ? std::max(c / 127.0f, -1.0f) : c;
            }
            case kUnsignedByte: {
                const float c = load<std::uint8_t>(at);
                return n ? c / 255.0f : c;
            }
            case kShort: {
                const float c = load<std::int16_t>(at);
                return n ? std::max(c / 32767.0f, -1.0f) : c;
            }
            case kUnsignedShort: {
                const float c = load<std::uint16_t>(at);
                return n ? c / 65535.0f : c;
            }
            case kUnsignedInt: return float(load<std::uint32_t>(at));
            default: return load<float>(at);
        }
    }
}

// The bytes of bufferViews[index], checked against its buffer.
Status view_bytes(const Context& context, int index, const std::string& where,
                  std::span<const std::uint8_t>& bytes) {
    const tinygltf::Model& gltf = context.gltf;
    if (index < 0 || std::size_t(index) >= gltf.bufferViews.size()) {
        return invalid_data(format("%s: bufferView %d does not exist (%zu buffer views)",
                                   where.c_str(), index, gltf.bufferViews.size()));
    }
    const tinygltf::BufferView& view = gltf.bufferViews[std::size_t(index)];
    if (view.buffer < 0 || std::size_t(view.buffer) >= gltf.buffers.size()) {
        return invalid_data(format("bufferViews[%d]: buffer %d does not exist (%zu buffers)", index,
                                   view.buffer, gltf.buffers.size()));
    }
    const std::vector<unsigned char>& data = gltf.buffers[std::size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
        return invalid_data(
            format("bufferViews[%d]: byteOffset %zu + byteLength %zu exceeds buffers[%d] (%zu "
                   "bytes)",
                   index, view.byteOffset, view.byteLength, view.buffer, data.size()));
    }
    bytes = std::span<const std::uint8_t>(data.data() + view.byteOffset, view.byteLength);
    return {};
}

// Checks that `count` elements of `element_bytes`, `stride` apart from `offset`, fit `bytes`.
Status check_fits(std::uint64_t offset, std::uint64_t stride, std::uint64_t count,
                  std::uint64_t element_bytes, std::size_t available, int view,
                  const std::string& where) {
    const std::uint64_t extent = stride * (count - 1) + element_bytes;
    if (offset > available || extent > available - offset) {
        return invalid_data(format(
            "%s: byteOffset %llu + %llu bytes exceeds bufferViews[%d] (length %zu)", where.c_str(),
            (unsigned long long)offset, (unsigned long long)extent, view, available));
    }
    return {};
}

// Decodes element `source` of `bytes` into element `target` of out.
template <class T>
Status decode_element(const std::uint8_t* element, const Layout& layout, std::uint32_t target,
                      T* out, const std::string& where) {
    T* destination = out + std::size_t(target) * layout.components;
    for (std::uint32_t c = 0; c < layout.components; ++c) {
        const T value = decode_component<T>(element + layout.offset_of(c), layout);
        if constexpr (!std::is_integral_v<T>) {
            if (!std::isfinite(value)) {
                return invalid_data(format("%s: element %u component %u is %s", where.c_str(),
                                           target, c, std::isnan(value) ? "NaN" : "infinite"));
            }
        }
        destination[c] = value;
    }
    return {};
}

template <class T>
Status apply_sparse(const Context& context, const tinygltf::Accessor& accessor,
                    const Layout& layout, const std::string& where, T* out) {
    const auto& sparse = accessor.sparse;
    const std::uint64_t count = accessor.count;
    if (sparse.count < 1 || std::uint64_t(sparse.count) > count) {
        return invalid_data(format("%s: sparse.count %d is not in [1, %llu]", where.c_str(),
                                   sparse.count, (unsigned long long)count));
    }
    const std::uint32_t index_bytes = component_size(sparse.indices.componentType);
    if (sparse.indices.componentType != kUnsignedByte &&
        sparse.indices.componentType != kUnsignedShort &&
        sparse.indices.componentType != kUnsignedInt) {
        return invalid_data(
            format("%s: sparse.indices.componentType %d is not an unsigned integer type",
                   where.c_str(), sparse.indices.componentType));
    }
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
        return invalid_data(format("%s: negative sparse byteOffset", where.c_str()));
    }
    std::span<const std::uint8_t> index_view;
    std::span<const std::uint8_t> value_view;
    LATTICESKIN_RETURN_IF_ERROR(
        view_bytes(context, sparse.indices.bufferView, where + ".sparse.indices", index_view));
    LATTICESKIN_RETURN_IF_ERROR(
        view_bytes(context, sparse.values.bufferView, where + ".sparse.values", value_view));
    const std::uint64_t n = std::uint64_t(sparse.count);
    LATTICESKIN_RETURN_IF_ERROR(check_fits(std::uint64_t(sparse.indices.byteOffset), index_bytes, n,
                                           index_bytes, index_view.size(),
                                           sparse.indices.bufferView, where + ".sparse.indices"));
    LATTICESKIN_RETURN_IF_ERROR(check_fits(
        std::uint64_t(sparse.values.byteOffset), layout.element_bytes, n, layout.element_bytes,
        value_view.size(), sparse.values.bufferView, where + ".sparse.values"));
    Layout index_layout;
    index_layout.component_type = sparse.indices.componentType;
    const std::uint8_t* indices = index_view.data() + sparse.indices.byteOffset;
    const std::uint8_t* values = value_view.data() + sparse.values.byteOffset;
    std::uint64_t previous = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint32_t target =
            decode_component<std::uint32_t>(indices + i * index_bytes, index_layout);
        if (target >= count || (i > 0 && target <= previous)) {
            return invalid_data(format(
                "%s: sparse index %llu is %u, %s", where.c_str(), (unsigned long long)i, target,
                target >= count ? "beyond the accessor count" : "not above the previous one"));
        }
        previous = target;
        LATTICESKIN_RETURN_IF_ERROR(
            decode_element(values + i * layout.element_bytes, layout, target, out, where));
    }
    return {};
}

}  // namespace

template <class T>
Status unpack_accessor(const Context& context, int index, const AccessorUse& use,
                       Unpacked<T>& out) {
    const std::vector<tinygltf::Accessor>& accessors = context.gltf.accessors;
    if (index < 0 || std::size_t(index) >= accessors.size()) {
        return invalid_data(
            format("accessors[%d] does not exist (%zu accessors)", index, accessors.size()));
    }
    const std::string where = format("accessors[%d]", index);
    const tinygltf::Accessor& accessor = accessors[std::size_t(index)];
    Layout layout;
    LATTICESKIN_RETURN_IF_ERROR(layout_of<T>(accessor, use, where, layout));
    const std::uint64_t count = accessor.count;
    if (count == 0) return invalid_data(format("%s: count is 0", where.c_str()));
    if (count > UINT32_MAX || count * layout.components > context.options.max_accessor_values) {
        return Status(StatusCode::out_of_memory,
                      format("%s: %llu x %u values exceed the limit of %llu", where.c_str(),
                             (unsigned long long)count, layout.components,
                             (unsigned long long)context.options.max_accessor_values));
    }
    context.decoded_values += count * layout.components;
    if (context.decoded_values > context.options.max_total_values) {
        return Status(StatusCode::out_of_memory,
                      format("%s: the file's accessors exceed the limit of %llu values in all",
                             where.c_str(), (unsigned long long)context.options.max_total_values));
    }
    // The data must be there before any memory is allocated for it: a count of millions
    // over a 36-byte buffer view is refused for what it is, not after allocating gigabytes.
    std::span<const std::uint8_t> bytes;
    std::uint64_t stride = 0;
    if (accessor.bufferView >= 0) {
        LATTICESKIN_RETURN_IF_ERROR(view_bytes(context, accessor.bufferView, where, bytes));
        const std::size_t declared_stride =
            context.gltf.bufferViews[std::size_t(accessor.bufferView)].byteStride;
        stride = declared_stride != 0 ? declared_stride : layout.element_bytes;
        if (stride < layout.element_bytes) {
            return invalid_data(format(
                "%s: byteStride %llu of bufferViews[%d] is smaller than its %u-byte elements",
                where.c_str(), (unsigned long long)stride, accessor.bufferView,
                layout.element_bytes));
        }
        LATTICESKIN_RETURN_IF_ERROR(check_fits(accessor.byteOffset, stride, count,
                                               layout.element_bytes, bytes.size(),
                                               accessor.bufferView, where));
    } else if (!accessor.sparse.isSparse) {
        return unsupported(
            format("%s: neither bufferView nor sparse (data from an extension?)", where.c_str()));
    }
    out.count = static_cast<std::uint32_t>(count);
    out.components = layout.components;
    out.values.assign(std::size_t(count) * layout.components, T(0));
    if (accessor.bufferView >= 0) {
        const std::uint8_t* first = bytes.data() + accessor.byteOffset;
        for (std::uint64_t i = 0; i < count; ++i) {
            LATTICESKIN_RETURN_IF_ERROR(decode_element(first + i * stride, layout, std::uint32_t(i),
                                                       out.values.data(), where));
        }
    }
    if (accessor.sparse.isSparse) {
        LATTICESKIN_RETURN_IF_ERROR(
            apply_sparse(context, accessor, layout, where, out.values.data()));
    }
    return {};
}

template Status unpack_accessor<float>(const Context&, int, const AccessorUse&, Unpacked<float>&);
template Status unpack_accessor<std::uint32_t>(const Context&, int, const AccessorUse&,
                                               Unpacked<std::uint32_t>&);

}  // namespace latticeskin::gltf
