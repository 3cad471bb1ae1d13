// Renderer::deform: deform once, draw in every pass (deformed_vertices.h).
#include <algorithm>
#include <string>

#include "latticeskin/common/memory.h"
#include "latticeskin/gl/shader_contract.h"
#include "programs.h"
#include "renderer_impl.h"
#include "shader_sources.h"
#include "state_guard.h"

namespace latticeskin::gl {

using detail::Access;

namespace {

constexpr GLuint kWorkGroupSize = 64;       // deform.comp's local_size_x
constexpr std::size_t kDeformedBytes = 24;  // per vertex: position, normal

// The compute program's stream samplers, by attribute, and their buffer texture formats.
struct StreamSampler {
    VertexAttribute attribute;
    const char* name;
    GLenum format;
};
constexpr StreamSampler kStreamSamplers[] = {
    {kAttributePosition, "u_positions", GL_RGB32F},
    {kAttributeNormal, "u_normals", GL_RGB32F},
    {kAttributeLatticeNormal, "u_lattice_normals", GL_RGB32F},
    {kAttributeCell, "u_cells", GL_R32UI},
    {kAttributeStu, "u_stu", GL_RGB32F},
    {kAttributeJoints, "u_joints", GL_RGBA16UI},
    {kAttributeWeights, "u_weights", GL_RGBA32F},
    {kAttributeBlend, "u_blend", GL_R32F},
};
constexpr int kStreamSamplerCount = 8;
// The stream textures' units follow the renderer's own five.
constexpr GLuint kFirstStreamUnit = 5;

const char* deformation_define(Deformation deformation) {
    switch (deformation) {
        case Deformation::lattice: return "#define DEFORM_LATTICE\n";
        case Deformation::direct: return "#define DEFORM_DIRECT\n";
        case Deformation::blend: return "#define DEFORM_BLEND\n";
        case Deformation::none: break;
    }
    return "";
}

}  // namespace

const char* to_string(DeformMethod method) {
    switch (method) {
        case DeformMethod::compute: return "compute";
        case DeformMethod::transform_feedback: return "transform feedback";
    }
    return "?";
}

DeformedVertices::DeformedVertices(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
DeformedVertices::DeformedVertices(DeformedVertices&&) noexcept = default;
DeformedVertices& DeformedVertices::operator=(DeformedVertices&&) noexcept = default;
DeformedVertices::~DeformedVertices() = default;
std::uint32_t DeformedVertices::buffer() const {
    return impl_->buffer.id();
}
std::uint32_t DeformedVertices::vertex_array() const {
    return impl_->vertex_array.id();
}

DeformMethod Renderer::deform_method() const {
    return impl_->deform_method;
}

Result<DeformedVertices> Renderer::create_deformed(const MeshBuffers& mesh) {
    const GlFunctions& gl = impl_->gl;
    const MeshBuffers::Impl& m = Access::impl(mesh);
    auto impl = new_unique<DeformedVertices::Impl>();
    impl->gl = &gl;
    impl->mesh = &m;
    StateGuard guard(gl, impl_->options.first_uniform_binding, impl_->options.first_texture_unit);
    impl->buffer = GlBuffer(gl);
    impl->vertex_array = GlVertexArray(gl);
    gl.BindVertexArray(impl->vertex_array.id());
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices.id());
    gl.BindBuffer(GL_ARRAY_BUFFER, impl->buffer.id());
    gl.VertexAttribPointer(kAttributePosition, 3, GL_FLOAT, GL_FALSE, kDeformedBytes, nullptr);
    gl.VertexAttribPointer(kAttributeNormal, 3, GL_FLOAT, GL_FALSE, kDeformedBytes,
                           reinterpret_cast<const void*>(std::uintptr_t{12}));
    gl.EnableVertexAttribArray(kAttributePosition);
    gl.EnableVertexAttribArray(kAttributeNormal);
    // The mesh's own streams for what deformation leaves alone.
    for (const VertexAttribute attribute : {kAttributeUv, kAttributeUv1, kAttributeColor}) {
        if (m.streams[attribute].id() == 0) continue;
        const StreamFormat format = stream_format(attribute);
        gl.BindBuffer(GL_ARRAY_BUFFER, m.streams[attribute].id());
        gl.VertexAttribPointer(attribute, format.components, format.type, GL_FALSE, 0, nullptr);
        gl.EnableVertexAttribArray(attribute);
    }
    return Access::make<DeformedVertices>(std::move(impl));
}

Status Renderer::deform(const MeshBuffers& mesh, DeformerBuffers* deformer, Deformation deformation,
                        VertexRange range, DeformedVertices& out) {
    Impl& r = *impl_;
    const GlFunctions& gl = r.gl;
    const MeshBuffers::Impl& m = Access::impl(mesh);
    DeformedVertices::Impl& d = Access::impl(out);
    if (d.mesh != &m)
        return invalid_argument("GL: deform: the deformed vertices are another mesh's");
    if (deformation == Deformation::none) {
        return invalid_argument("GL: deform: Deformation::none deforms nothing");
    }
    if (range.count == 0) return {};
    LATTICESKIN_RETURN_IF_ERROR(r.check_inputs("deform", m, deformer, deformation));
    if (range.first > m.vertex_count || range.count > m.vertex_count - range.first) {
        return invalid_argument(format("GL: deform: vertices [%u, +%u) of %u", range.first,
                                       range.count, m.vertex_count));
    }
    if (d.capacity < m.vertex_capacity) {
        const CopyWriteBindingGuard binding(gl);
        d.capacity = m.vertex_capacity;
        gl.BindBuffer(GL_COPY_WRITE_BUFFER, d.buffer.id());
        gl.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(d.capacity * kDeformedBytes),
                      nullptr, GL_DYNAMIC_COPY);
    }
    if (r.deform_method == DeformMethod::compute)
        return r.compute_pass(m, deformer, deformation, range, d);
    return r.feedback_pass(mesh, deformer, deformation, range, true, {}, {}, d.buffer.id(),
                           static_cast<GLintptr>(range.first * kDeformedBytes));
}

Status Renderer::Impl::compute_pass(const MeshBuffers::Impl& m, DeformerBuffers* deformer,
                                    Deformation deformation, VertexRange range,
                                    DeformedVertices::Impl& out) {
    const FfdPath ffd_path = deformer != nullptr ? path_for(Access::impl(*deformer).lattice) : path;
    const FfdPath program_path = deformation == Deformation::direct ? FfdPath::uniform : ffd_path;
    UniquePtr<ShaderProgram>& slot = compute_programs[static_cast<std::size_t>(
        static_cast<int>(deformation) * kFfdPathCount + static_cast<int>(program_path))];
    StateGuard guard(gl, options.first_uniform_binding, options.first_texture_unit,
                     StateGuard::kMaxTextureUnits, true);
    if (!slot) {
        String header = "#version 430 core\n";
        header += capacity_defines(capacities);
        header += deformation_define(deformation);
        Vector<ShaderSource> pieces = {{"header", header}};
        const Vector<ShaderSource> contract = contract_sources({deformation, program_path, false});
        pieces.insert(pieces.end(), contract.begin(), contract.end());
        pieces.push_back({"deform.comp", shader_sources::deform_comp});
        ProgramSources sources;
        sources.compute = pieces;
        Result<ShaderProgram> built = ShaderProgram::build(
            gl, format("deform %s %s", to_string(deformation), to_string(program_path)), sources);
        if (!built) return built.status();
        slot = new_unique<ShaderProgram>(std::move(built).value());
        bind_contract_resources(gl, slot->id(), bindings);
        for (int s = 0; s < kStreamSamplerCount; ++s) {
            const GLint location = slot->uniform(kStreamSamplers[s].name);
            if (location >= 0) {
                gl.Uniform1i(location,
                             static_cast<GLint>(options.first_texture_unit + kFirstStreamUnit + s));
            }
        }
    }
    gl.UseProgram(slot->id());
    if (deformer != nullptr) {
        bind_storage(Access::impl(*deformer), deformation, ffd_path, slot->id(), bindings);
    }
    for (int s = 0; s < kStreamSamplerCount; ++s) {
        const StreamSampler& sampler = kStreamSamplers[s];
        const GlBuffer& stream = m.streams[sampler.attribute];
        if (!stream) continue;
        GlTexture& texture = out.streams[sampler.attribute];
        gl.ActiveTexture(GL_TEXTURE0 + options.first_texture_unit + kFirstStreamUnit +
                         static_cast<GLuint>(s));
        if (!texture) texture = GlTexture(gl);
        gl.BindTexture(GL_TEXTURE_BUFFER, texture.id());
        // Re-pointed every pass: a grown stream has new storage.
        gl.TexBuffer(GL_TEXTURE_BUFFER, sampler.format, stream.id());
    }
    gl.Uniform1i(slot->uniform("u_first"), static_cast<GLint>(range.first));
    gl.Uniform1i(slot->uniform("u_count"), static_cast<GLint>(range.count));
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, out.buffer.id());
    gl.DispatchCompute((range.count + kWorkGroupSize - 1) / kWorkGroupSize, 1, 1);
    // Draws read the result as vertex attributes.
    gl.MemoryBarrier(GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT);
    return {};
}

}  // namespace latticeskin::gl
