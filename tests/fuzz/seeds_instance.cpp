// Seeds of the instance target: short call programs (see fuzz_instance.cpp) that play, fade,
// layer, change the level of detail and step frames with ordinary arguments, for mutations to
// start from.
#include <cstring>

#include "seed_support.h"

namespace {

using namespace latticeskin;

struct Writer {
    std::vector<std::uint8_t> bytes;
    Writer& op(std::uint8_t code) {
        bytes.push_back(code);
        return *this;
    }
    Writer& u8(std::uint8_t v) {
        bytes.push_back(v);
        return *this;
    }
    Writer& u32(std::uint32_t v) {
        for (int k = 0; k < 4; ++k)
            bytes.push_back(std::uint8_t(v >> (8 * k)));
        return *this;
    }
    Writer& f32(float v) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        return u32(bits);
    }
    Writer& frames(int n, float dt) {
        for (int i = 0; i < n; ++i)
            op(0).f32(dt);
        return *this;
    }
};

std::vector<fuzz::Seed> instance_seeds(const std::optional<std::filesystem::path>&) {
    std::vector<fuzz::Seed> seeds;
    Writer play;
    play.op(3).u8(0).u8(1).f32(1.0f).f32(0.0f).frames(8, 1.0f / 30.0f);
    seeds.push_back({"play.bin", play.bytes});

    Writer layers;
    layers.op(3).u8(0).u8(1).f32(1.0f).f32(0.0f);
    layers.op(5).u8(0).f32(0.3f).f32(-1.0f).u8(2).f32(0.5f).u8(1).f32(0.2f);  // additive
    layers.frames(4, 0.05f);
    layers.op(7).u8(1).f32(0.0f).f32(0.5f);  // fade the additive layer out
    layers.op(4).u8(0).f32(0.4f).u8(3).f32(2.0f);
    layers.frames(6, 0.1f);
    seeds.push_back({"layers.bin", layers.bytes});

    Writer lod;
    lod.op(3).u8(0).u8(1).f32(1.0f).f32(0.5f);
    lod.op(10).u8(2).f32(1.0f).f32(64.0f).f32(0.5f).u8(3).u32(128);  // pixels mode
    lod.op(11).f32(2000.0f).frames(4, 0.02f);
    lod.op(11).f32(1.0f).frames(6, 0.02f);  // far: merges back
    lod.op(10).u8(1).f32(1e-3f).f32(64.0f).f32(0.5f).u8(4).u32(0);
    lod.frames(4, 0.02f).op(1).op(2).f32(0.0f);
    seeds.push_back({"lod.bin", lod.bytes});

    Writer refused;
    refused.op(0).f32(-1.0f).op(3).u8(9).u8(0).f32(1.0f).f32(0.0f);
    refused.op(6).u8(200).u32(7).f32(2.0f).op(12).u8(250).u8(0).op(13).f32(1.0f);
    refused.frames(2, 0.1f);
    seeds.push_back({"refused.bin", refused.bytes});
    return seeds;
}

}  // namespace

int main(int argc, char** argv) {
    return fuzz::run_seed_generator(argc, argv, instance_seeds);
}
