// Checkpoints of a run (issue 9): everything the next step needs, written atomically so
// that a killed run resumes from the last one and continues bit for bit.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::io
{

/// Named arrays of doubles: the internal state of a wall or an integrator, stored
/// bit-exactly (native byte order).
using StateArrays = std::map<std::string, std::vector<double>>;

/// A checkpoint that cannot be used: missing, corrupt, or from another scene or build.
/// The message says which and what differs.
class CheckpointError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// One rank's part of a checkpoint: metadata (time, step, scene, build, output state)
/// and the arrays.
struct CheckpointData
{
  nlohmann::json meta;
  StateArrays arrays;
};

/// Write @p data as step @p step of the checkpoint in DIR/checkpoint/ (collective under
/// MPI: every rank writes its own file step<N>.rank<r>.bin, written to a temporary file,
/// fsync'ed and renamed; then rank 0 names the step in DIR/checkpoint/latest, atomically,
/// and removes the older steps). A crash at any point leaves the previous checkpoint
/// usable. Throws OutputError on a failed write (on every rank).
void write_checkpoint(const std::string& dir, long step, const CheckpointData& data);

/// True if DIR/checkpoint/latest exists.
bool has_checkpoint(const std::string& dir);

/// Read this rank's part of the checkpoint named by DIR/checkpoint/latest. Throws
/// CheckpointError if it is missing, truncated or corrupt (checksum), or was written by
/// another number of MPI ranks.
CheckpointData read_checkpoint(const std::string& dir);

/// Remove DIR/checkpoint/ (rank 0; after a run that completed).
void remove_checkpoint(const std::string& dir);

/// Bit pattern of a double as 16 hex digits (exact comparison in JSON metadata).
std::string hex_bits(double v);

/// The double whose hex_bits() are @p bits (NaN if @p bits is not 16 hex digits).
double double_from_hex_bits(const std::string& bits);

/// FNV-1a 64-bit hash of @p n bytes, continuing from @p h.
std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull);

} // namespace capsule::io
