#include "latticeskin/gl/renderer.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <array>
#include <memory>

#include "latticeskin/gl/shader_contract.h"
#include "objects.h"
#include "programs.h"
#include "renderer_impl.h"
#include "state_guard.h"

namespace latticeskin::gl {

using detail::Access;

namespace {

constexpr int kMaxLatticeAxis = 1024;  // the shaders' 10-bit cell coordinates
constexpr GLint kMaxUniformBlockBytes = 65536;

Status unavailable(std::string message) {
    return Status(StatusCode::unavailable, std::move(message));
}

VertexStage stage_of(Deformation deformation) {
    switch (deformation) {
        case Deformation::lattice: return VertexStage::lattice;
        case Deformation::direct: return VertexStage::direct;
        case Deformation::blend: return VertexStage::blend;
        case Deformation::none: return VertexStage::passthrough;
    }
    return VertexStage::passthrough;
}

Status check_lattice_shape(const char* what, const LatticeShape& lattice) {
    for (const int n : {lattice.nx, lattice.ny, lattice.nz}) {
        if (n < 4 || n > kMaxLatticeAxis) {
            return invalid_argument(
                format("GL: %s: a %dx%dx%d lattice; each axis needs 4..%d control points", what,
                       lattice.nx, lattice.ny, lattice.nz, kMaxLatticeAxis));
        }
    }
    return {};
}

}  // namespace

const char* to_string(FfdPath path) {
    switch (path) {
        case FfdPath::uniform: return "uniform";
        case FfdPath::texture: return "texture";
        case FfdPath::buffer: return "buffer";
    }
    return "?";
}

std::optional<FfdPath> parse_ffd_path(std::string_view name) {
    for (int p = 0; p < kFfdPathCount; ++p) {
        if (name == to_string(static_cast<FfdPath>(p))) return static_cast<FfdPath>(p);
    }
    return std::nullopt;
}

Texture2D::Texture2D(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
Texture2D::Texture2D(Texture2D&&) noexcept = default;
Texture2D& Texture2D::operator=(Texture2D&&) noexcept = default;
Texture2D::~Texture2D() = default;
int Texture2D::width() const {
    return impl_->width;
}
int Texture2D::height() const {
    return impl_->height;
}

// ---------------------------------------------------------------------------------------------

Result<const RendererProgram*> Renderer::Impl::program(const ProgramKey& key) {
    UniquePtr<RendererProgram>& slot = programs[static_cast<std::size_t>(program_slot(key))];
    if (!slot) {
        Result<RendererProgram> built =
            build_program(gl, key, capacities, bindings, base_color_unit, emissive_unit);
        if (!built) return built.status();
        slot = new_unique<RendererProgram>(std::move(built).value());
    }
    return slot.get();
}

bool Renderer::Impl::path_holds(FfdPath candidate, const LatticeShape& lattice) const {
    switch (candidate) {
        case FfdPath::uniform: return lattice.control_point_count() <= capacities.control_points;
        case FfdPath::texture:
            return std::max({lattice.nx, lattice.ny, lattice.nz}) <= max_3d_texture_size;
        case FfdPath::buffer:  // 3 texels a point (ffd_buffer.glsl)
            return std::uint64_t(lattice.control_point_count()) * 3 <= max_texture_buffer_size;
    }
    return false;
}

FfdPath Renderer::Impl::path_for(const LatticeShape& lattice) const {
    if (path_holds(path, lattice)) return path;
    // Fastest eligible path that holds the lattice, by the check's timings when there are any.
    FfdPath best = FfdPath::buffer;
    double best_ms = 0;
    bool found = false;
    for (int p = 0; p < kFfdPathCount; ++p) {
        const auto candidate = static_cast<FfdPath>(p);
        if (!path_holds(candidate, lattice)) continue;
        if (check && ((candidate == FfdPath::texture && !check->texture_eligible) ||
                      (candidate == FfdPath::buffer && !check->buffer_eligible))) {
            continue;
        }
        const double ms =
            check ? check->milliseconds[p] : (candidate == FfdPath::buffer ? 0.0 : 1.0);
        if (!found || ms < best_ms) {
            best = candidate;
            best_ms = ms;
            found = true;
        }
    }
    return best;
}

Status Renderer::Impl::check_inputs(const char* what, const MeshBuffers::Impl& mesh,
                                    const DeformerBuffers* deformer,
                                    Deformation deformation) const {
    const MeshLayout& layout = mesh.layout;
    const char* kind = to_string(deformation);
    if (mesh.vertex_count == 0)
        return invalid_argument(format("GL: %s: the mesh has no vertices", what));
    const bool lattice = deformation == Deformation::lattice || deformation == Deformation::blend;
    const bool skin = deformation == Deformation::direct || deformation == Deformation::blend;
    if (lattice && layout.lattice.nx == 0) {
        return invalid_argument(
            format("GL: %s: %s vertices need the embedding streams, and the mesh's "
                   "layout has no lattice",
                   what, kind));
    }
    if (skin && layout.joint_count == 0) {
        return invalid_argument(
            format("GL: %s: %s vertices need the skin streams, and the mesh's "
                   "layout has no joints",
                   what, kind));
    }
    if (deformation == Deformation::blend && !layout.blend) {
        return invalid_argument(format("GL: %s: blend vertices need the blend stream", what));
    }
    if (!lattice && !skin) return {};
    if (deformer == nullptr) {
        return invalid_argument(format("GL: %s: %s vertices need a DeformerBuffers", what, kind));
    }
    const DeformerBuffers::Impl& d = Access::impl(*deformer);
    if (lattice) {
        if (d.lattice != layout.lattice) {
            return invalid_argument(
                format("GL: %s: the deformer's %dx%dx%d lattice is not the mesh's %dx%dx%d", what,
                       d.lattice.nx, d.lattice.ny, d.lattice.nz, layout.lattice.nx,
                       layout.lattice.ny, layout.lattice.nz));
        }
        if (!d.has_control_points) {
            return invalid_argument(format("GL: %s: set_control_points was never called", what));
        }
    }
    if (skin && d.joint_count < layout.joint_count) {
        return invalid_argument(
            format("GL: %s: %u joint matrices set, the mesh's skin has %u joints", what,
                   d.joint_count, layout.joint_count));
    }
    return {};
}

void Renderer::Impl::bind_inputs(DeformerBuffers* deformer, Deformation deformation,
                                 const RendererProgram& program, FfdPath ffd_path) {
    if (deformation == Deformation::none) return;
    bind_storage(Access::impl(*deformer), deformation, ffd_path, program.program.id(), bindings);
}

void Renderer::Impl::bind_storage(DeformerBuffers::Impl& d, Deformation deformation,
                                  FfdPath ffd_path, GLuint program, const ContractBindings& where) {
    if (deformation == Deformation::lattice || deformation == Deformation::blend) {
        bind_control_points(d, ffd_path, where.control_point_block, where.control_point_unit);
        const GLint lattice_size = gl.GetUniformLocation(program, kLatticeSizeUniform);
        if (lattice_size >= 0) gl.Uniform3i(lattice_size, d.lattice.nx, d.lattice.ny, d.lattice.nz);
    }
    if (deformation == Deformation::direct || deformation == Deformation::blend) {
        bind_skinning_matrices(d, where.joint_block);
    }
}

Status Renderer::Impl::feedback_pass(const MeshBuffers& mesh, DeformerBuffers* deformer,
                                     Deformation deformation, VertexRange range, bool with_normals,
                                     std::span<glm::vec3> positions, std::span<glm::vec3> normals,
                                     GLuint target, GLintptr offset) {
    const MeshBuffers::Impl& m = Access::impl(mesh);
    LATTICESKIN_RETURN_IF_ERROR(check_inputs("deform_vertices", m, deformer, deformation));
    if (range.count == 0 || range.first > m.vertex_count ||
        range.count > m.vertex_count - range.first) {
        return invalid_argument(format("GL: deform_vertices: vertices [%u, +%u) of %u", range.first,
                                       range.count, m.vertex_count));
    }
    const std::size_t floats = with_normals ? 6 : 3;
    StateGuard guard(gl, options.first_uniform_binding, options.first_texture_unit);
    const FfdPath ffd_path = deformer != nullptr ? path_for(Access::impl(*deformer).lattice) : path;
    Result<const RendererProgram*> program = this->program(
        {stage_of(deformation), ffd_path, with_normals ? Outputs::lit : Outputs::positions});
    if (!program) return program.status();
    gl.UseProgram((*program)->program.id());
    bind_inputs(deformer, deformation, **program, ffd_path);
    const std::size_t bytes = range.count * floats * sizeof(float);
    if (target != 0) {
        gl.BindBufferRange(GL_TRANSFORM_FEEDBACK_BUFFER, 0, target, offset,
                           static_cast<GLsizeiptr>(bytes));
    } else {
        if (!feedback) feedback = GlBuffer(gl);
        gl.BindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, feedback.id());
        if (bytes > feedback_capacity) {
            feedback_capacity = bytes;
            gl.BufferData(GL_TRANSFORM_FEEDBACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr,
                          GL_STREAM_READ);
        }
    }
    gl.BindVertexArray(m.vertex_array.id());
    gl.Enable(GL_RASTERIZER_DISCARD);
    gl.BeginTransformFeedback(GL_POINTS);
    gl.DrawArrays(GL_POINTS, static_cast<GLint>(range.first), static_cast<GLsizei>(range.count));
    gl.EndTransformFeedback();
    if (target != 0) return {};
    if (positions.empty()) {
        gl.Finish();
        return {};
    }
    feedback_staging.resize(range.count * floats);
    gl.GetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                        feedback_staging.data());
    for (std::uint32_t v = 0; v < range.count; ++v) {
        const float* record = feedback_staging.data() + v * floats;
        positions[v] = glm::vec3(record[0], record[1], record[2]);
        if (with_normals) normals[v] = glm::vec3(record[3], record[4], record[5]);
    }
    return {};
}

// ---------------------------------------------------------------------------------------------

Renderer::Renderer(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

Result<Renderer> Renderer::create(GetProcAddress get_proc_address, const RendererOptions& options) {
    GlVersion version;
    Result<GlFunctions> loaded = load_gl_functions(get_proc_address, &version);
    if (!loaded) return loaded.status();
    auto impl = new_unique<Impl>();
    impl->gl = *loaded;
    impl->description = version.description;
    impl->options = options;
    const GlFunctions& gl = impl->gl;
    GLint block_size = 0, vertex_blocks = 0, vertex_textures = 0, texture_units = 0, bindings = 0;
    gl.GetIntegerv(GL_MAX_UNIFORM_BLOCK_SIZE, &block_size);
    gl.GetIntegerv(GL_MAX_VERTEX_UNIFORM_BLOCKS, &vertex_blocks);
    gl.GetIntegerv(GL_MAX_VERTEX_TEXTURE_IMAGE_UNITS, &vertex_textures);
    gl.GetIntegerv(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, &texture_units);
    gl.GetIntegerv(GL_MAX_UNIFORM_BUFFER_BINDINGS, &bindings);
    gl.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &impl->max_3d_texture_size);
    gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &impl->max_texture_size);
    GLint buffer_texels = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &buffer_texels);
    impl->max_texture_buffer_size = static_cast<std::uint32_t>(buffer_texels);
    if (vertex_blocks < 2 || vertex_textures < 1) {
        return unavailable(
            format("GL: %s has %d vertex uniform blocks and %d vertex texture units; "
                   "the renderer needs 2 and 1",
                   version.description.c_str(), vertex_blocks, vertex_textures));
    }
    if (options.first_uniform_binding + 2 > static_cast<std::uint32_t>(bindings) ||
        options.first_texture_unit + 5 > static_cast<std::uint32_t>(texture_units)) {
        return invalid_argument(format(
            "GL: uniform bindings %u-%u or texture units %u-%u exceed the "
            "context's %d and %d",
            options.first_uniform_binding, options.first_uniform_binding + 1,
            options.first_texture_unit, options.first_texture_unit + 4, bindings, texture_units));
    }
    impl->bindings = {options.first_uniform_binding, options.first_uniform_binding + 1,
                      options.first_texture_unit, options.first_texture_unit + 1,
                      options.first_texture_unit + 2};
    impl->base_color_unit = options.first_texture_unit + 3;
    impl->emissive_unit = options.first_texture_unit + 4;
    // Capped at 64 KiB: the shaders declare the whole block and every deformer allocates it,
    // and some drivers report far more than a lattice or skin needs.
    const auto block_bytes =
        static_cast<std::uint32_t>(std::min(block_size, kMaxUniformBlockBytes));
    impl->capacities.control_points = block_bytes / 16u;
    impl->capacities.joints = block_bytes / 64u;

    {
        StateGuard guard(gl, options.first_uniform_binding, options.first_texture_unit);
        impl->white = GlTexture(gl);
        const std::uint8_t white[4] = {255, 255, 255, 255};
        gl.ActiveTexture(GL_TEXTURE0 + impl->base_color_unit);
        gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl.BindTexture(GL_TEXTURE_2D, impl->white.id());
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    if (options.deform_method == DeformMethod::compute && !gl.compute) {
        return unavailable(
            format("GL: deform_method compute needs OpenGL 4.3; %s", version.description.c_str()));
    }
    impl->deform_method = options.deform_method.value_or(
        gl.compute ? DeformMethod::compute : DeformMethod::transform_feedback);
    Renderer renderer(std::move(impl));
    if (options.ffd_path) {
        renderer.impl_->path = *options.ffd_path;
    } else {
        Result<PathCheck> check = renderer.check_paths();
        if (!check) return check.status();
        renderer.impl_->path = check->fastest_eligible;
    }
    return renderer;
}

const GlFunctions& Renderer::gl() const {
    return impl_->gl;
}
const String& Renderer::gl_description() const {
    return impl_->description;
}
FfdPath Renderer::ffd_path() const {
    return impl_->path;
}
void Renderer::set_ffd_path(FfdPath path) {
    impl_->path = path;
}
FfdPath Renderer::ffd_path_for(const DeformerBuffers& deformer) const {
    return impl_->path_for(Access::impl(deformer).lattice);
}
std::uint32_t Renderer::uniform_capacity() const {
    return impl_->capacities.control_points;
}
std::uint32_t Renderer::joint_capacity() const {
    return impl_->capacities.joints;
}
const std::optional<PathCheck>& Renderer::path_check() const {
    return impl_->check;
}

Result<MeshBuffers> Renderer::create_mesh(const MeshLayout& layout) {
    if (layout.lattice != LatticeShape{}) {
        LATTICESKIN_RETURN_IF_ERROR(check_lattice_shape("create_mesh", layout.lattice));
    }
    if (layout.joint_count > impl_->capacities.joints) {
        return invalid_argument(format("GL: create_mesh: %u joints; the joint block holds %u",
                                       layout.joint_count, impl_->capacities.joints));
    }
    if (layout.blend && (layout.lattice == LatticeShape{} || layout.joint_count == 0)) {
        return invalid_argument("GL: create_mesh: a blend stream needs both a lattice and joints");
    }
    auto impl = new_unique<MeshBuffers::Impl>();
    impl->gl = &impl_->gl;
    impl->layout = layout;
    StateGuard guard(impl_->gl, impl_->options.first_uniform_binding,
                     impl_->options.first_texture_unit);
    set_up_vertex_array(*impl);
    return Access::make<MeshBuffers>(std::move(impl));
}

Result<DeformerBuffers> Renderer::create_deformer(const LatticeShape& lattice,
                                                  std::uint32_t joint_capacity) {
    LATTICESKIN_RETURN_IF_ERROR(check_lattice_shape("create_deformer", lattice));
    if (joint_capacity > impl_->capacities.joints) {
        return invalid_argument(
            format("GL: create_deformer: %u joints; the joint block holds %u "
                   "(GL_MAX_UNIFORM_BLOCK_SIZE / 64)",
                   joint_capacity, impl_->capacities.joints));
    }
    if (!impl_->path_holds(FfdPath::buffer, lattice) &&
        !impl_->path_holds(FfdPath::texture, lattice)) {
        return invalid_argument(
            format("GL: create_deformer: a %dx%dx%d lattice fits no storage of %s", lattice.nx,
                   lattice.ny, lattice.nz, impl_->description.c_str()));
    }
    auto impl = new_unique<DeformerBuffers::Impl>();
    impl->gl = &impl_->gl;
    impl->lattice = lattice;
    impl->joint_capacity = joint_capacity;
    impl->uniform_capacity = impl_->capacities.control_points;
    impl->control_points.assign(lattice.control_point_count(), glm::vec4(0.0f));
    impl->skinning_matrices.assign(joint_capacity, glm::mat4(1.0f));
    return Access::make<DeformerBuffers>(std::move(impl));
}

Result<Texture2D> Renderer::create_texture(int width, int height,
                                           std::span<const std::uint8_t> rgba) {
    if (width < 1 || height < 1 || width > impl_->max_texture_size ||
        height > impl_->max_texture_size) {
        return invalid_argument(
            format("GL: create_texture: %dx%d (limit %d)", width, height, impl_->max_texture_size));
    }
    if (rgba.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4u) {
        return invalid_argument(
            format("GL: create_texture: %zu bytes for %dx%d RGBA8", rgba.size(), width, height));
    }
    const GlFunctions& gl = impl_->gl;
    StateGuard guard(gl, impl_->options.first_uniform_binding, impl_->options.first_texture_unit);
    auto impl = new_unique<Texture2D::Impl>();
    impl->texture = GlTexture(gl);
    impl->width = width;
    impl->height = height;
    gl.ActiveTexture(GL_TEXTURE0 + impl_->base_color_unit);
    gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    for (const GLenum parameter :
         {GL_UNPACK_ROW_LENGTH, GL_UNPACK_SKIP_ROWS, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SWAP_BYTES}) {
        gl.PixelStorei(parameter, 0);
    }
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.BindTexture(GL_TEXTURE_2D, impl->texture.id());
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                  rgba.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    return Access::make<Texture2D>(std::move(impl));
}

Status Renderer::Impl::draw(const char* what, const DrawSource& source, const Camera& camera,
                            const DrawOptions& options) {
    const MeshBuffers::Impl& m = source.mesh;
    for (const auto& [name, texcoord] :
         {std::pair("base_color_texcoord", options.base_color_texcoord),
          std::pair("emissive_texcoord", options.emissive_texcoord)}) {
        if (texcoord > 1 || (texcoord == 1 && !m.layout.uv1)) {
            return invalid_argument(format("GL: %s: %s %u needs a mesh with that uv set (uv1: %s)",
                                           what, name, texcoord, m.layout.uv1 ? "yes" : "no"));
        }
    }
    if (options.alpha_mode == AlphaMode::mask && !(options.alpha_cutoff >= 0.0f)) {
        return invalid_argument(format("GL: %s: alpha cutoff %g is not >= 0", what,
                                       static_cast<double>(options.alpha_cutoff)));
    }
    for (int k = 0; k < kDeformationCount; ++k) {
        const auto deformation = static_cast<Deformation>(k);
        const Vector<IndexRange>& ranges = m.ranges[static_cast<std::size_t>(k)];
        if (ranges.empty()) continue;
        if (source.batch != nullptr) {
            LATTICESKIN_RETURN_IF_ERROR(check_batch(what, m, *source.batch, deformation));
        } else if (source.deformed == nullptr) {
            LATTICESKIN_RETURN_IF_ERROR(check_inputs(what, m, source.deformer, deformation));
        }
        for (const IndexRange& range : ranges) {
            if (range.first > m.index_count || range.count > m.index_count - range.first) {
                return invalid_argument(format("GL: %s: %s range [%u, +%u) exceeds the %u indices",
                                               what, to_string(deformation), range.first,
                                               range.count, m.index_count));
            }
        }
    }
    // Pre-deformed vertices are all drawn by one program: adjacent ranges make one call.
    draw_runs.clear();
    for (int k = 0; k < kDeformationCount && source.deformed != nullptr; ++k) {
        const Vector<IndexRange>& ranges = m.ranges[static_cast<std::size_t>(k)];
        draw_runs.insert(draw_runs.end(), ranges.begin(), ranges.end());
    }
    std::sort(draw_runs.begin(), draw_runs.end(),
              [](const IndexRange& a, const IndexRange& b) { return a.first < b.first; });
    std::size_t runs = 0;
    for (const IndexRange& range : draw_runs) {
        if (runs > 0 && draw_runs[runs - 1].first + draw_runs[runs - 1].count == range.first) {
            draw_runs[runs - 1].count += range.count;
        } else {
            draw_runs[runs++] = range;
        }
    }
    draw_runs.resize(runs);

    StateGuard guard(gl, this->options.first_uniform_binding, this->options.first_texture_unit);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    const bool blended = options.alpha_mode == AlphaMode::blend;
    gl.DepthMask(blended ? GL_FALSE : GL_TRUE);
    if (blended) {
        gl.Enable(GL_BLEND);
        gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        gl.BlendEquationSeparate(GL_FUNC_ADD, GL_FUNC_ADD);
    } else {
        gl.Disable(GL_BLEND);
    }
    gl.Disable(GL_RASTERIZER_DISCARD);
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.Disable(GL_POLYGON_OFFSET_LINE);
    gl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    // glTF: a mirroring transform (negative determinant) turns the winding of front faces.
    gl.FrontFace(glm::determinant(glm::mat3(options.model)) < 0.0f ? GL_CW : GL_CCW);
    gl.CullFace(GL_BACK);
    if (options.cull_back_faces) {
        gl.Enable(GL_CULL_FACE);
    } else {
        gl.Disable(GL_CULL_FACE);
    }
    gl.ActiveTexture(GL_TEXTURE0 + base_color_unit);
    gl.BindTexture(GL_TEXTURE_2D, options.base_color_texture != nullptr
                                      ? Access::impl(*options.base_color_texture).texture.id()
                                      : white.id());
    gl.ActiveTexture(GL_TEXTURE0 + emissive_unit);
    gl.BindTexture(GL_TEXTURE_2D, options.emissive_texture != nullptr
                                      ? Access::impl(*options.emissive_texture).texture.id()
                                      : white.id());
    gl.BindVertexArray(source.deformed != nullptr ? source.deformed->vertex_array.id()
                                                  : m.vertex_array.id());
    const glm::mat4 model_view_projection = camera.projection * camera.view * options.model;
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(options.model)));
    const glm::vec3 light = glm::normalize(options.light_direction);
    const FfdPath ffd_path =
        source.deformer != nullptr ? path_for(Access::impl(*source.deformer).lattice) : path;

    const int passes = options.wireframe ? 2 : 1;
    for (int pass = 0; pass < passes; ++pass) {
        const Outputs outputs = pass == 0 ? Outputs::lit : Outputs::positions;
        if (pass == 1) {
            gl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
            gl.Enable(GL_POLYGON_OFFSET_LINE);
            gl.PolygonOffset(-1.0f, -1.0f);
        }
        for (int k = 0; k < kDeformationCount; ++k) {
            const auto deformation = static_cast<Deformation>(k);
            const std::span<const IndexRange> ranges =
                source.deformed != nullptr
                    ? (deformation == Deformation::none ? std::span<const IndexRange>(draw_runs)
                                                        : std::span<const IndexRange>())
                    : std::span<const IndexRange>(m.ranges[static_cast<std::size_t>(k)]);
            if (ranges.empty()) continue;
            Result<const RendererProgram*> program =
                this->program({stage_of(deformation), ffd_path, outputs, source.batch != nullptr});
            if (!program) return program.status();
            const RendererProgram& p = **program;
            gl.UseProgram(p.program.id());
            if (source.batch != nullptr) {
                bind_batch_storage(*source.batch, p.program.id(), bindings);
            } else if (source.deformed == nullptr) {
                bind_inputs(source.deformer, deformation, p, ffd_path);
            }
            gl.UniformMatrix4fv(p.model_view_projection, 1, GL_FALSE, &model_view_projection[0][0]);
            if (outputs == Outputs::lit) {
                gl.UniformMatrix3fv(p.normal_matrix, 1, GL_FALSE, &normal_matrix[0][0]);
                gl.Uniform3f(p.light_direction, light.x, light.y, light.z);
                gl.Uniform4f(p.base_color, options.base_color.r, options.base_color.g,
                             options.base_color.b, options.base_color.a);
                gl.Uniform1i(p.base_color_texcoord,
                             static_cast<GLint>(options.base_color_texcoord));
                gl.Uniform1i(p.vertex_colors, m.layout.colors ? 1 : 0);
                gl.Uniform3f(p.emissive, options.emissive.r, options.emissive.g,
                             options.emissive.b);
                gl.Uniform1i(p.emissive_texcoord, static_cast<GLint>(options.emissive_texcoord));
                gl.Uniform1i(p.alpha_mode, static_cast<GLint>(options.alpha_mode));
                gl.Uniform1f(p.alpha_cutoff, options.alpha_cutoff);
            } else {
                gl.Uniform4f(p.color, options.wireframe_color.r, options.wireframe_color.g,
                             options.wireframe_color.b, options.wireframe_color.a);
            }
            for (const IndexRange& range : ranges) {
                const auto* offset =
                    reinterpret_cast<const void*>(static_cast<std::uintptr_t>(range.first) * 4u);
                if (source.batch != nullptr) {
                    gl.DrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(range.count),
                                             GL_UNSIGNED_INT, offset,
                                             static_cast<GLsizei>(source.batch->count));
                } else {
                    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(range.count),
                                    GL_UNSIGNED_INT, offset);
                }
            }
        }
    }
    return {};
}

Status Renderer::draw(const MeshBuffers& mesh, DeformerBuffers* deformer, const Camera& camera,
                      const DrawOptions& options) {
    return impl_->draw("draw", {Access::impl(mesh), deformer, nullptr, nullptr}, camera, options);
}

Status Renderer::draw_instances(const MeshBuffers& mesh, InstanceBatch& batch, const Camera& camera,
                                const DrawOptions& options) {
    return impl_->draw("draw_instances",
                       {Access::impl(mesh), nullptr, &Access::impl(batch), nullptr}, camera,
                       options);
}

Status Renderer::draw_deformed(const MeshBuffers& mesh, const DeformedVertices& deformed,
                               const Camera& camera, const DrawOptions& options) {
    const DeformedVertices::Impl& d = Access::impl(deformed);
    if (d.mesh != &Access::impl(mesh)) {
        return invalid_argument("GL: draw_deformed: the deformed vertices are another mesh's");
    }
    if (d.capacity < mesh.vertex_count()) {
        return invalid_argument(
            format("GL: draw_deformed: %u vertices deformed, the mesh has %u (deform first)",
                   d.capacity, mesh.vertex_count()));
    }
    return impl_->draw("draw_deformed", {Access::impl(mesh), nullptr, nullptr, &d}, camera,
                       options);
}

Status Renderer::bind_deformer(DeformerBuffers& deformer, FfdPath path, std::uint32_t program,
                               const ContractBindings& bindings) {
    Impl& r = *impl_;
    DeformerBuffers::Impl& d = Access::impl(deformer);
    if (!d.has_control_points) {
        return invalid_argument("GL: bind_deformer: set_control_points was never called");
    }
    if (!r.path_holds(path, d.lattice)) {
        return invalid_argument(
            format("GL: bind_deformer: the %s path cannot hold a %dx%dx%d lattice", to_string(path),
                   d.lattice.nx, d.lattice.ny, d.lattice.nz));
    }
    r.bind_storage(d, Deformation::blend, path, program, bindings);
    return {};
}

Status Renderer::draw_cage(DeformerBuffers& deformer, const Camera& camera, const glm::mat4& model,
                           const glm::vec4& color) {
    Impl& r = *impl_;
    const GlFunctions& gl = r.gl;
    DeformerBuffers::Impl& d = Access::impl(deformer);
    if (!d.has_control_points) {
        return invalid_argument("GL: draw_cage: set_control_points was never called");
    }
    StateGuard guard(gl, r.options.first_uniform_binding, r.options.first_texture_unit);
    const FfdPath ffd_path = r.path_for(d.lattice);
    Result<const RendererProgram*> program =
        r.program({VertexStage::cage, ffd_path, Outputs::positions});
    if (!program) return program.status();
    const RendererProgram& p = **program;
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_RASTERIZER_DISCARD);
    gl.UseProgram(p.program.id());
    r.bind_inputs(&deformer, Deformation::lattice, p, ffd_path);
    const glm::mat4 model_view_projection = camera.projection * camera.view * model;
    gl.UniformMatrix4fv(p.model_view_projection, 1, GL_FALSE, &model_view_projection[0][0]);
    gl.Uniform4f(p.color, color.r, color.g, color.b, color.a);
    bind_cage(d);
    gl.DrawElements(GL_LINES, static_cast<GLsizei>(d.cage_index_count), GL_UNSIGNED_INT, nullptr);
    return {};
}

Status Renderer::deform_vertices(const MeshBuffers& mesh, DeformerBuffers* deformer,
                                 Deformation deformation, VertexRange range,
                                 std::span<glm::vec3> positions, std::span<glm::vec3> normals) {
    if (positions.size() != range.count || (!normals.empty() && normals.size() != range.count)) {
        return invalid_argument(
            format("GL: deform_vertices: %zu positions and %zu normals for %u vertices",
                   positions.size(), normals.size(), range.count));
    }
    return impl_->feedback_pass(mesh, deformer, deformation, range, !normals.empty(), positions,
                                normals);
}

Status Renderer::run_vertex_stage(const MeshBuffers& mesh, DeformerBuffers* deformer,
                                  Deformation deformation, VertexRange range, bool with_normals) {
    return impl_->feedback_pass(mesh, deformer, deformation, range, with_normals, {}, {});
}

}  // namespace latticeskin::gl
