#include <algorithm>
#include <cmath>
#include <vector>

#include "convert.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::gltf {

namespace {

anim::TextureWrap wrap_of(int mode) {
    switch (mode) {
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return anim::TextureWrap::clamp_to_edge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return anim::TextureWrap::mirrored_repeat;
        default: return anim::TextureWrap::repeat;
    }
}

anim::TextureFilter filter_of(int filter) {
    switch (filter) {
        case TINYGLTF_TEXTURE_FILTER_NEAREST: return anim::TextureFilter::nearest;
        case TINYGLTF_TEXTURE_FILTER_LINEAR: return anim::TextureFilter::linear;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
            return anim::TextureFilter::nearest_mipmap_nearest;
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
            return anim::TextureFilter::linear_mipmap_nearest;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
            return anim::TextureFilter::nearest_mipmap_linear;
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
            return anim::TextureFilter::linear_mipmap_linear;
        default: return anim::TextureFilter::unspecified;
    }
}

// A colour factor of `size` finite values (left at its default when absent).
Status read_factor(const std::vector<double>& source, std::size_t material, const char* name,
                   float* out, std::size_t size) {
    if (source.empty()) return {};
    if (source.size() != size) {
        return invalid_data(format("materials[%zu]: %s has %zu values, not %zu", material, name,
                                   source.size(), size));
    }
    for (std::size_t c = 0; c < size; ++c) {
        if (!std::isfinite(source[c])) {
            return invalid_data(format("materials[%zu]: %s is not finite", material, name));
        }
        out[c] = float(source[c]);
    }
    return {};
}

// A texture reference: an index into the textures (or none) and the TEXCOORD_n it reads. Only
// TEXCOORD_0 and TEXCOORD_1 are drawn; a higher set is warned about and read as TEXCOORD_0.
template <class Info>
Status read_texture(const Context& context, const Info& info, std::size_t material,
                    const char* name, std::int32_t& texture, std::uint32_t& texcoord) {
    if (info.index < 0) return {};
    if (std::size_t(info.index) >= context.gltf.textures.size()) {
        return invalid_data(format("materials[%zu]: %s %d does not exist (%zu textures)", material,
                                   name, info.index, context.gltf.textures.size()));
    }
    texture = info.index;
    if (info.texCoord < 0) {
        return invalid_data(
            format("materials[%zu]: %s.texCoord %d is negative", material, name, info.texCoord));
    }
    if (info.texCoord > 1) {
        context.warn(
            format("materials[%zu]: %s reads TEXCOORD_%d; only TEXCOORD_0 and "
                   "TEXCOORD_1 are drawn, TEXCOORD_0 is used",
                   material, name, info.texCoord));
        return {};
    }
    texcoord = std::uint32_t(info.texCoord);
    return {};
}

}  // namespace

Status convert_materials(const Context& context, anim::Model& model) {
    const tinygltf::Model& gltf = context.gltf;
    for (std::size_t i = 0; i < gltf.images.size(); ++i) {
        const tinygltf::Image& source = gltf.images[i];
        anim::Image image;
        image.name = source.name;
        image.mime_type = source.mimeType;
        image.uri = source.uri;
        image.encoded.assign(source.image.begin(), source.image.end());
        // The import's image loader only read the header (see import.cpp).
        if (source.width > 0 && source.height > 0) {
            const std::uint64_t pixels = std::uint64_t(source.width) * std::uint64_t(source.height);
            if (pixels > context.options.max_image_pixels) {
                return Status(
                    StatusCode::out_of_memory,
                    format("images[%zu]: %d x %d pixels exceed the limit of %llu", i, source.width,
                           source.height, (unsigned long long)context.options.max_image_pixels));
            }
            image.width = std::uint32_t(source.width);
            image.height = std::uint32_t(source.height);
            image.channels = std::uint32_t(std::max(source.component, 0));
        } else {
            context.warn(format(
                "images[%zu]: stb_image cannot read its header (unknown format, corrupt, or too "
                "large for it); it cannot be decoded",
                i));
        }
        model.images.push_back(std::move(image));
    }

    for (std::size_t i = 0; i < gltf.textures.size(); ++i) {
        const tinygltf::Texture& source = gltf.textures[i];
        anim::Texture texture;
        if (source.source >= std::int64_t(gltf.images.size()) || source.source < -1) {
            return invalid_data(format("textures[%zu]: source %d does not exist (%zu images)", i,
                                       source.source, gltf.images.size()));
        }
        texture.image = source.source;
        if (source.sampler >= 0) {
            if (std::size_t(source.sampler) >= gltf.samplers.size()) {
                return invalid_data(
                    format("textures[%zu]: sampler %d does not exist (%zu samplers)", i,
                           source.sampler, gltf.samplers.size()));
            }
            const tinygltf::Sampler& sampler = gltf.samplers[std::size_t(source.sampler)];
            texture.wrap_s = wrap_of(sampler.wrapS);
            texture.wrap_t = wrap_of(sampler.wrapT);
            texture.mag_filter = filter_of(sampler.magFilter);
            texture.min_filter = filter_of(sampler.minFilter);
        }
        model.textures.push_back(texture);
    }

    for (std::size_t i = 0; i < gltf.materials.size(); ++i) {
        const tinygltf::Material& source = gltf.materials[i];
        const tinygltf::PbrMetallicRoughness& pbr = source.pbrMetallicRoughness;
        anim::Material material;
        material.name = source.name;
        LATTICESKIN_RETURN_IF_ERROR(read_factor(pbr.baseColorFactor, i, "baseColorFactor",
                                                &material.base_color_factor.x, 4));
        LATTICESKIN_RETURN_IF_ERROR(read_factor(source.emissiveFactor, i, "emissiveFactor",
                                                &material.emissive_factor.x, 3));
        LATTICESKIN_RETURN_IF_ERROR(read_texture(context, pbr.baseColorTexture, i,
                                                 "baseColorTexture", material.base_color_texture,
                                                 material.base_color_texcoord));
        LATTICESKIN_RETURN_IF_ERROR(read_texture(context, source.emissiveTexture, i,
                                                 "emissiveTexture", material.emissive_texture,
                                                 material.emissive_texcoord));
        if (source.alphaMode.empty() || source.alphaMode == "OPAQUE") {
            material.alpha_mode = anim::AlphaMode::opaque;
        } else if (source.alphaMode == "MASK") {
            material.alpha_mode = anim::AlphaMode::mask;
        } else if (source.alphaMode == "BLEND") {
            material.alpha_mode = anim::AlphaMode::blend;
        } else {
            return invalid_data(
                format("materials[%zu]: alphaMode \"%s\" is not OPAQUE, MASK or BLEND", i,
                       source.alphaMode.c_str()));
        }
        if (!std::isfinite(source.alphaCutoff) || source.alphaCutoff < 0.0) {
            return invalid_data(format("materials[%zu]: alphaCutoff %g is not a number >= 0", i,
                                       source.alphaCutoff));
        }
        material.alpha_cutoff = float(source.alphaCutoff);
        material.double_sided = source.doubleSided;
        model.materials.push_back(std::move(material));
    }
    return {};
}

}  // namespace latticeskin::gltf
