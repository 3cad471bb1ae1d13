#include "latticeskin/lattice/lattice_file.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "lattice_internal.h"
#include "latticeskin/common/binary_file.h"

namespace latticeskin::lattice {

namespace {

using detail::LatticeAccess;

constexpr FileMagic magic = {'L', 'S', 'K', 'L', 'A', 'T', 'T', '\0'};
// The first version with periodic axes.
constexpr std::uint32_t periodic_version = 2;
// nx, ny, nz, (version 2: periodic axes,) LTT dims (u32 each), LTT origin and cube edge (f64
// each).
std::size_t fixed_payload_size(std::uint32_t version) {
    return (version >= periodic_version ? 7 : 6) * 4 + 4 * 8;
}
// Largest LTT a file may declare (64 MiB of cells); more is corrupt, not a lattice.
constexpr std::uint64_t max_file_cubes = std::uint64_t(1) << 24;
constexpr std::uint64_t max_file_size =
    file_header_size + 7 * 4 + 4 * 8 + max_lattice_points * 24 + max_file_cubes * 4;

Status file_error(StatusCode code, std::string_view name, const std::string& message) {
    return Status(code, std::string(name) + ": " + message);
}

// A failure of the checks shared with offline::build_lattice, where the caller's points are
// arguments: here they come from the file, so the file is at fault (invalid_data; out_of_memory
// stays).
Status file_status(const Status& status, std::string_view name) {
    const StatusCode code =
        status.code() == StatusCode::invalid_argument ? StatusCode::invalid_data : status.code();
    return file_error(code, name, status.message());
}

}  // namespace

Vector<std::uint8_t> save_lattice(const Lattice& lattice) {
    const LatticeDims& dims = lattice.dims();
    const Ltt& table = lattice.ltt();
    const std::uint32_t version = dims.periodic != 0 ? periodic_version : 1;
    ByteWriter payload;
    payload.u32(dims.nx);
    payload.u32(dims.ny);
    payload.u32(dims.nz);
    if (version >= periodic_version) payload.u32(dims.periodic);
    for (int a = 0; a < 3; ++a)
        payload.u32(table.dims()[a]);
    for (int a = 0; a < 3; ++a)
        payload.f64(table.origin()[a]);
    payload.f64(table.cube_edge());
    for (const glm::dvec3& p : lattice.rest_points()) {
        for (int a = 0; a < 3; ++a)
            payload.f64(p[a]);
    }
    for (std::uint32_t cube = 0; cube < table.cube_count(); ++cube)
        payload.u32(table.cell(cube));
    return frame_file(magic, version, payload.data());
}

Result<Lattice> load_lattice(std::span<const std::uint8_t> bytes, std::string_view name) {
    Result<FramedPayload> unframed =
        unframe_file(bytes, name, magic, 1, lattice_file_version, "lattice");
    if (!unframed) return unframed.status();
    const std::span<const std::uint8_t> payload = unframed->payload;
    const std::uint32_t version = unframed->version;
    const std::size_t fixed_size = fixed_payload_size(version);
    if (payload.size() < fixed_size) {
        return file_error(StatusCode::invalid_data, name,
                          format("payload of %zu bytes is shorter than its %zu-byte size fields",
                                 payload.size(), fixed_size));
    }

    ByteReader reader(payload);
    LatticeDims dims;
    dims.nx = reader.u32();
    dims.ny = reader.u32();
    dims.nz = reader.u32();
    if (version >= periodic_version) {
        const std::uint32_t periodic = reader.u32();
        if (periodic > 7) {
            return file_error(StatusCode::invalid_data, name,
                              format("periodic axes 0x%x name an axis beyond z", periodic));
        }
        dims.periodic = static_cast<std::uint8_t>(periodic);
    }
    glm::uvec3 grid;
    for (int a = 0; a < 3; ++a)
        grid[a] = reader.u32();
    glm::dvec3 origin;
    for (int a = 0; a < 3; ++a)
        origin[a] = reader.f64();
    const double edge = reader.f64();
    if (Status status = validate_dims(dims); !status.ok()) {
        return file_status(status, name);
    }
    const std::uint64_t cubes = std::uint64_t(grid.x) * grid.y * grid.z;
    if (grid.x == 0 || grid.y == 0 || grid.z == 0 || cubes > max_file_cubes) {
        return file_error(StatusCode::invalid_data, name,
                          format("LTT of %ux%ux%u cubes is empty or larger than %llu cubes", grid.x,
                                 grid.y, grid.z, static_cast<unsigned long long>(max_file_cubes)));
    }
    const std::uint64_t expected = fixed_size + dims.point_count() * 24 + cubes * 4;
    if (expected != payload.size()) {
        return file_error(StatusCode::invalid_data, name,
                          format("a %ux%ux%u lattice with %llu LTT cubes needs %llu payload bytes, "
                                 "the file has %zu",
                                 dims.nx, dims.ny, dims.nz, static_cast<unsigned long long>(cubes),
                                 static_cast<unsigned long long>(expected), payload.size()));
    }
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z) ||
        !(edge > 0.0) || !std::isfinite(edge)) {
        return file_error(StatusCode::invalid_data, name,
                          format("LTT origin (%g, %g, %g) or cube edge %g is not finite and "
                                 "positive",
                                 origin.x, origin.y, origin.z, edge));
    }

    Vector<glm::dvec3> points(dims.point_count());
    for (glm::dvec3& p : points) {
        for (int a = 0; a < 3; ++a)
            p[a] = reader.f64();
    }
    Lattice lattice = LatticeAccess::blank();
    if (Status status = LatticeAccess::init_geometry(lattice, dims, std::move(points));
        !status.ok()) {
        return file_status(status, name);
    }

    Ltt& table = LatticeAccess::ltt(lattice);
    LatticeAccess::dims(table) = grid;
    LatticeAccess::origin(table) = origin;
    LatticeAccess::cube_edge(table) = edge;
    // Embedding reports points off the grid as outside, so the grid must cover the region.
    const Aabb& region = lattice.region_bounds();
    const glm::dvec3 grid_max = origin + glm::dvec3(grid) * edge;
    if (!glm::all(glm::lessThanEqual(origin, region.min)) ||
        !glm::all(glm::greaterThanEqual(grid_max, region.max))) {
        return file_error(StatusCode::invalid_data, name,
                          "the LTT grid does not cover the lattice's deformable region");
    }
    if (Status status = LatticeAccess::fill_ltt_candidates(lattice, table); !status.ok()) {
        return file_status(status, name);
    }
    Vector<std::uint32_t>& cells = LatticeAccess::cells(table);
    cells.resize(cubes);
    const std::uint32_t cell_count = dims.cell_count();
    for (std::uint32_t cube = 0; cube < cubes; ++cube) {
        const std::uint32_t cell = reader.u32();
        cells[cube] = cell;
        if (cell == outside_cell) continue;
        const std::span<const std::uint32_t> candidates = table.candidates(cube);
        const bool listed = cell < cell_count && std::find(candidates.begin(), candidates.end(),
                                                           cell) != candidates.end();
        if (!listed) {
            return file_error(
                StatusCode::invalid_data, name,
                format("LTT cube %u holds cell %u, which cannot reach that cube", cube, cell));
        }
    }
    return lattice;
}

Status save_lattice_file(const Lattice& lattice, const std::filesystem::path& path) {
    return write_file(path, save_lattice(lattice));
}

Result<Lattice> load_lattice_file(const std::filesystem::path& path) {
    Result<Vector<std::uint8_t>> bytes = read_file(path, max_file_size, "lattice");
    if (!bytes) return bytes.status();
    return load_lattice(*bytes, path.string());
}

}  // namespace latticeskin::lattice
