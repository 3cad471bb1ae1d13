// Lattice + LTT files (§4.2: a library of lattices prepared ahead of time).
//
// Format, little-endian throughout:
//   header (32 bytes): magic "LSKLATT\0", u32 version (1 or 2), u32 reserved (0),
//                      u64 payload byte count, u64 FNV-1a 64 checksum of the payload
//   payload: u32 nx, ny, nz; version 2 only: u32 periodic axes (LatticeDims::periodic, 0..7);
//            u32 LTT dims x, y, z; f64 LTT origin x, y, z; f64 cube edge;
//            f64 control points [nx*ny*nz][3] (point order as in lattice.h);
//            u32 LTT cell per cube [cubes] (x fastest; 0xFFFFFFFF: none)
// Version 1 has no periodic axes. save_lattice writes the oldest version that holds the
// lattice (1 unless it wraps), so files of non-periodic lattices stay readable by older builds;
// load_lattice reads both.
// The file keeps what is costly to compute (the raster sweep's cells); the candidate lists and
// the per-cell data are derived from the points again on loading, so they cannot disagree.
// Loading checks every size against the bytes present before allocating, verifies the
// checksum, then validates the lattice exactly as offline::build_lattice does (finite, non-folding)
// and the table's consistency (grid covers the region, each cube's cell can reach the cube), so
// a truncated, corrupted or mismatched file is an error whose message starts with its name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::lattice {

// The newest version this build writes and reads (it reads every version from 1).
inline constexpr std::uint32_t lattice_file_version = 2;

Vector<std::uint8_t> save_lattice(const Lattice& lattice);
Status save_lattice_file(const Lattice& lattice, const std::filesystem::path& path);

// `name` prefixes every error message (a file name, or a label for bytes from elsewhere).
Result<Lattice> load_lattice(std::span<const std::uint8_t> bytes, std::string_view name);
Result<Lattice> load_lattice_file(const std::filesystem::path& path);

}  // namespace latticeskin::lattice
