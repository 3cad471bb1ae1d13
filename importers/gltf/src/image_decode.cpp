#include "latticeskin/gltf/image_decode.h"

#include <stb_image.h>

#include <climits>
#include <cstring>
#include <new>

namespace latticeskin::gltf {

Result<DecodedImage> decode_image(const anim::Image& image, std::uint64_t max_pixels) {
    const std::string name =
        image.name.empty() ? std::string("image") : "image \"" + std::string(image.name) + "\"";
    if (image.encoded.empty() || image.encoded.size() > std::size_t(INT_MAX)) {
        return invalid_data(format("%s: no encoded data to decode", name.c_str()));
    }
    const auto* bytes = reinterpret_cast<const stbi_uc*>(image.encoded.data());
    const int size = int(image.encoded.size());
    int width = 0;
    int height = 0;
    int channels = 0;
    if (stbi_info_from_memory(bytes, size, &width, &height, &channels) != 1) {
        return unsupported(
            format("%s: not a format stb_image decodes (%s)", name.c_str(), stbi_failure_reason()));
    }
    if (width <= 0 || height <= 0 || std::uint64_t(width) * std::uint64_t(height) > max_pixels) {
        return Status(StatusCode::out_of_memory,
                      format("%s: %d x %d pixels exceed the limit of %llu", name.c_str(), width,
                             height, (unsigned long long)max_pixels));
    }
    int decoded_width = 0;
    int decoded_height = 0;
    stbi_uc* pixels =
        stbi_load_from_memory(bytes, size, &decoded_width, &decoded_height, &channels, 4);
    if (pixels == nullptr)
        return invalid_data(format("%s: cannot decode: %s", name.c_str(), stbi_failure_reason()));
    DecodedImage decoded;
    decoded.width = std::uint32_t(decoded_width);
    decoded.height = std::uint32_t(decoded_height);
    try {
        decoded.rgba.assign(pixels,
                            pixels + std::size_t(decoded_width) * std::size_t(decoded_height) * 4);
    } catch (const std::bad_alloc&) {
        stbi_image_free(pixels);
        return Status(StatusCode::out_of_memory, format("%s: out of memory", name.c_str()));
    }
    stbi_image_free(pixels);
    return decoded;
}

}  // namespace latticeskin::gltf
