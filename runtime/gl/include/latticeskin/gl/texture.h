// A base-colour texture (RGBA8, linear filtering, repeat), made by Renderer::create_texture.
#pragma once

#include <memory>
#include "latticeskin/common/memory.h"

namespace latticeskin::gl {

namespace detail {
struct Access;  // the renderer's way in (src/objects.h)
}

class Texture2D {
public:
    Texture2D(Texture2D&&) noexcept;
    Texture2D& operator=(Texture2D&&) noexcept;
    ~Texture2D();

    int width() const;
    int height() const;

    struct Impl;

private:
    friend struct detail::Access;
    explicit Texture2D(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
