// InstanceBatch and the renderer's instanced draws (instance_batch.h).
#include <algorithm>
#include <cmath>

#include "latticeskin/common/finite.h"
#include "latticeskin/gl/shader_contract.h"
#include "renderer_impl.h"
#include "state_guard.h"

namespace latticeskin::gl {

using detail::Access;

namespace {

constexpr float kSteps = 65535.0f;  // 16-bit quantisation

}  // namespace

InstanceBatch::InstanceBatch(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
InstanceBatch::InstanceBatch(InstanceBatch&&) noexcept = default;
InstanceBatch& InstanceBatch::operator=(InstanceBatch&&) noexcept = default;
InstanceBatch::~InstanceBatch() = default;

std::uint32_t InstanceBatch::count() const {
    return impl_->count;
}
std::uint32_t InstanceBatch::capacity() const {
    return impl_->capacity;
}
const LatticeShape& InstanceBatch::lattice() const {
    return impl_->lattice;
}
std::uint32_t InstanceBatch::joint_count() const {
    return impl_->joint_count;
}
std::uint32_t InstanceBatch::upload_bytes_per_instance() const {
    return impl_->lattice.control_point_count() * 8u + 32u + impl_->joint_count * 48u;
}
glm::vec3 InstanceBatch::error_bound(std::uint32_t instance) const {
    return glm::vec3(impl_->frames[2 * std::size_t(instance) + 1]) / (2.0f * kSteps);
}

Status InstanceBatch::set_instance(std::uint32_t instance,
                                   std::span<const glm::vec3> control_points,
                                   std::span<const glm::mat4> skinning_matrices) {
    Impl& b = *impl_;
    const std::uint32_t n = b.lattice.control_point_count();
    if (instance >= b.capacity) {
        return invalid_argument(
            format("GL: set_instance: instance %u of a batch of %u", instance, b.capacity));
    }
    if (control_points.size() != n || skinning_matrices.size() != b.joint_count) {
        return invalid_argument(
            format("GL: set_instance: %zu control points and %zu joint matrices for %u and %u",
                   control_points.size(), skinning_matrices.size(), n, b.joint_count));
    }
    glm::vec3 low(std::numeric_limits<float>::infinity()), high(-low);
    for (std::size_t i = 0; i < control_points.size(); ++i) {
        if (!is_finite(control_points[i])) {
            return invalid_argument(format("GL: set_instance: control point %zu is not finite", i));
        }
        low = glm::min(low, control_points[i]);
        high = glm::max(high, control_points[i]);
    }
    for (std::size_t j = 0; j < skinning_matrices.size(); ++j) {
        for (int c = 0; c < 4; ++c) {
            if (!is_finite(glm::vec3(skinning_matrices[j][c])) ||
                !std::isfinite(skinning_matrices[j][c].w)) {
                return invalid_argument(
                    format("GL: set_instance: joint matrix %zu is not finite", j));
            }
        }
    }
    const glm::vec3 scale = high - low;
    const glm::vec3 inverse(scale.x > 0.0f ? 1.0f / scale.x : 0.0f,
                            scale.y > 0.0f ? 1.0f / scale.y : 0.0f,
                            scale.z > 0.0f ? 1.0f / scale.z : 0.0f);
    b.frames[2 * std::size_t(instance)] = glm::vec4(low, 0.0f);
    b.frames[2 * std::size_t(instance) + 1] = glm::vec4(scale, 0.0f);
    std::uint16_t* q = &b.points[std::size_t(instance) * n * 4];
    for (std::size_t i = 0; i < control_points.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
            // Rounded to the nearest step (unit is in [0, 1] up to rounding).
            const float unit = (control_points[i][a] - low[a]) * inverse[a];
            q[4 * i + a] = static_cast<std::uint16_t>(std::clamp(unit, 0.0f, 1.0f) * kSteps + 0.5f);
        }
        q[4 * i + 3] = 0;
    }
    glm::vec4* rows = &b.joints[std::size_t(instance) * b.joint_count * 3];
    for (std::size_t j = 0; j < skinning_matrices.size(); ++j) {
        const glm::mat4 transposed = glm::transpose(skinning_matrices[j]);
        rows[3 * j] = transposed[0];
        rows[3 * j + 1] = transposed[1];
        rows[3 * j + 2] = transposed[2];
    }
    b.set[instance] = 1;
    if (b.dirty_first >= b.dirty_end) {
        b.dirty_first = instance;
        b.dirty_end = instance + 1;
    } else {
        b.dirty_first = std::min(b.dirty_first, instance);
        b.dirty_end = std::max(b.dirty_end, instance + 1);
    }
    return {};
}

Status InstanceBatch::set_count(std::uint32_t count) {
    Impl& b = *impl_;
    if (count > b.capacity) {
        return invalid_argument(
            format("GL: set_count: %u instances in a batch of %u", count, b.capacity));
    }
    for (std::uint32_t k = 0; k < count; ++k) {
        if (b.set[k] == 0) {
            return invalid_argument(format("GL: set_count: instance %u was never set", k));
        }
    }
    b.count = count;
    return {};
}

Result<InstanceBatch> Renderer::create_batch(const LatticeShape& lattice, std::uint32_t joint_count,
                                             std::uint32_t capacity) {
    Impl& r = *impl_;
    if (capacity == 0) return invalid_argument("GL: create_batch: room for 0 instances");
    for (const int axis : {lattice.nx, lattice.ny, lattice.nz}) {
        if (axis < 4 || axis > 1024) {
            return invalid_argument(
                format("GL: create_batch: a %dx%dx%d lattice", lattice.nx, lattice.ny, lattice.nz));
        }
    }
    const std::uint64_t texels = std::uint64_t(lattice.control_point_count()) * capacity;
    const std::uint64_t joint_texels = std::uint64_t(joint_count) * 3 * capacity;
    if (texels > r.max_texture_buffer_size || joint_texels > r.max_texture_buffer_size) {
        return invalid_argument(format(
            "GL: create_batch: %u instances of %u control points and %u joints exceed the "
            "%u texels of a buffer texture",
            capacity, lattice.control_point_count(), joint_count, r.max_texture_buffer_size));
    }
    const GlFunctions& gl = r.gl;
    auto impl = new_unique<InstanceBatch::Impl>();
    impl->gl = &gl;
    impl->lattice = lattice;
    impl->joint_count = joint_count;
    impl->capacity = capacity;
    impl->points.assign(texels * 4, 0);
    impl->frames.assign(2 * std::size_t(capacity), glm::vec4(0.0f));
    impl->joints.assign(std::max<std::uint64_t>(joint_texels, 1), glm::vec4(0.0f));
    impl->set.assign(capacity, 0);
    StateGuard guard(gl, r.options.first_uniform_binding, r.options.first_texture_unit);
    const CopyWriteBindingGuard binding(gl);
    const struct {
        GlBuffer& buffer;
        GlTexture& texture;
        std::size_t bytes;
        GLenum format;
    } storages[] = {
        {impl->points_buffer, impl->points_texture, impl->points.size() * 2, GL_RGBA16},
        {impl->frames_buffer, impl->frames_texture, impl->frames.size() * 16, GL_RGBA32F},
        {impl->joints_buffer, impl->joints_texture, impl->joints.size() * 16, GL_RGBA32F},
    };
    gl.ActiveTexture(GL_TEXTURE0 + r.bindings.control_point_unit);
    for (const auto& storage : storages) {
        storage.buffer = GlBuffer(gl);
        storage.texture = GlTexture(gl);
        gl.BindBuffer(GL_COPY_WRITE_BUFFER, storage.buffer.id());
        gl.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(storage.bytes), nullptr,
                      GL_STREAM_DRAW);
        gl.BindTexture(GL_TEXTURE_BUFFER, storage.texture.id());
        gl.TexBuffer(GL_TEXTURE_BUFFER, storage.format, storage.buffer.id());
    }
    return Access::make<InstanceBatch>(std::move(impl));
}

Status Renderer::Impl::check_batch(const char* what, const MeshBuffers::Impl& mesh,
                                   const InstanceBatch::Impl& batch,
                                   Deformation deformation) const {
    if (deformation == Deformation::none) {
        return invalid_argument(
            format("GL: %s: the mesh has rigid (none) ranges; instances "
                   "deform by the lattice or the skin",
                   what));
    }
    const bool lattice = deformation == Deformation::lattice || deformation == Deformation::blend;
    const bool skin = deformation == Deformation::direct || deformation == Deformation::blend;
    if (lattice && mesh.layout.lattice != batch.lattice) {
        return invalid_argument(
            format("GL: %s: the batch's %dx%dx%d lattice is not the mesh's %dx%dx%d", what,
                   batch.lattice.nx, batch.lattice.ny, batch.lattice.nz, mesh.layout.lattice.nx,
                   mesh.layout.lattice.ny, mesh.layout.lattice.nz));
    }
    if (skin && (mesh.layout.joint_count == 0 || batch.joint_count < mesh.layout.joint_count)) {
        return invalid_argument(format("GL: %s: %s vertices need %u joints, the batch has %u", what,
                                       to_string(deformation), mesh.layout.joint_count,
                                       batch.joint_count));
    }
    if (batch.count == 0)
        return invalid_argument(format("GL: %s: the batch has no instances", what));
    return {};
}

void Renderer::Impl::bind_batch_storage(InstanceBatch::Impl& b, GLuint program,
                                        const ContractBindings& where) {
    if (b.dirty_first < b.dirty_end) {
        const CopyWriteBindingGuard binding(gl);
        const std::size_t n = b.lattice.control_point_count();
        const auto upload = [&](const GlBuffer& buffer, const void* data,
                                std::size_t per_instance) {
            gl.BindBuffer(GL_COPY_WRITE_BUFFER, buffer.id());
            gl.BufferSubData(GL_COPY_WRITE_BUFFER,
                             static_cast<GLintptr>(b.dirty_first * per_instance),
                             static_cast<GLsizeiptr>((b.dirty_end - b.dirty_first) * per_instance),
                             static_cast<const std::byte*>(data) + b.dirty_first * per_instance);
        };
        upload(b.points_buffer, b.points.data(), n * 8);
        upload(b.frames_buffer, b.frames.data(), 32);
        if (b.joint_count > 0) upload(b.joints_buffer, b.joints.data(), b.joint_count * 48u);
        b.dirty_first = b.dirty_end = 0;
    }
    const std::pair<std::uint32_t, const GlTexture*> units[] = {
        {where.control_point_unit, &b.points_texture},
        {where.instance_frame_unit, &b.frames_texture},
        {where.instance_joint_unit, &b.joints_texture},
    };
    for (const auto& [unit, texture] : units) {
        gl.ActiveTexture(GL_TEXTURE0 + unit);
        gl.BindTexture(GL_TEXTURE_BUFFER, texture->id());
    }
    const GLint size = gl.GetUniformLocation(program, kLatticeSizeUniform);
    if (size >= 0) gl.Uniform3i(size, b.lattice.nx, b.lattice.ny, b.lattice.nz);
    const GLint joints = gl.GetUniformLocation(program, kInstanceJointCountUniform);
    if (joints >= 0) gl.Uniform1i(joints, static_cast<GLint>(b.joint_count));
}

Status Renderer::bind_batch(InstanceBatch& batch, std::uint32_t program,
                            const ContractBindings& bindings) {
    impl_->bind_batch_storage(Access::impl(batch), program, bindings);
    return {};
}

}  // namespace latticeskin::gl
