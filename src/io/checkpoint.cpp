#include "io/checkpoint.h"

#include "io/output.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <mpi.h>
#include <sstream>
#include <unistd.h>

namespace capsule::io
{
namespace
{
constexpr const char* magic = "CAPSULE-CHECKPOINT 1\n";

int mpi_rank(int* size = nullptr)
{
  int init = 0, rank = 0, n = 1;
  MPI_Initialized(&init);
  if (init)
  {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &n);
  }
  if (size)
    *size = n;
  return rank;
}

/// 1 on every rank if @p ok on every rank (collective).
bool all_ok(bool ok)
{
  int init = 0, v = ok ? 1 : 0;
  MPI_Initialized(&init);
  if (init)
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return v == 1;
}

std::filesystem::path cdir(const std::string& dir)
{
  return std::filesystem::path(dir) / "checkpoint";
}

std::string rank_file(long step, int rank)
{
  return fmt::format("step{}.rank{}.bin", step, rank);
}

/// Write @p bytes to @p path through path.tmp + fsync + rename; false with @p why.
bool write_atomic(const std::string& path, const std::string& bytes, std::string& why)
{
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  if (fd < 0)
  {
    why = std::strerror(errno);
    return false;
  }
  std::size_t done = 0;
  while (done < bytes.size())
  {
    ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR)
      continue;
    if (w <= 0)
    {
      why = w < 0 ? std::strerror(errno) : "short write";
      ::close(fd);
      ::unlink(tmp.c_str());
      return false;
    }
    done += std::size_t(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0)
  {
    why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  // The rename itself is durable once the directory is synced.
  int dfd = ::open(std::filesystem::path(path).parent_path().c_str(), O_RDONLY);
  if (dfd >= 0)
  {
    ::fsync(dfd);
    ::close(dfd);
  }
  return true;
}
} // namespace

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h)
{
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i)
    h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

std::string hex_bits(double v)
{
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return fmt::format("{:016x}", b);
}

double double_from_hex_bits(const std::string& bits)
{
  if (bits.size() != 16 || bits.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    return std::nan("");
  const std::uint64_t b = std::stoull(bits, nullptr, 16);
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

void write_checkpoint(const std::string& dir, long step, const CheckpointData& data)
{
  int nranks = 1;
  const int rank = mpi_rank(&nranks);
  namespace fs = std::filesystem;
  std::error_code ec;
  bool ok = true;
  std::string why;
  if (rank == 0)
  {
    fs::create_directories(cdir(dir), ec);
    if (ec)
      ok = false, why = "cannot create '" + cdir(dir).string() + "': " + ec.message();
  }
  if (!all_ok(ok))
    throw OutputError(why.empty() ? "cannot create the checkpoint directory" : why);
  // Header: JSON with the metadata, the array names and sizes, and the checksum of the
  // binary part that follows it.
  nlohmann::json h;
  h["meta"] = data.meta;
  h["step"] = step;
  h["rank"] = rank;
  h["ranks"] = nranks;
  std::string bin;
  for (const auto& [name, v] : data.arrays)
  {
    h["arrays"].push_back({{"name", name}, {"size", v.size()}});
    bin.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  h["checksum"] = fmt::format("{:016x}", fnv1a(bin.data(), bin.size()));
  const std::string head = h.dump();
  std::string bytes = magic + std::to_string(head.size()) + "\n" + head + "\n" + bin;
  const std::string path = (cdir(dir) / rank_file(step, rank)).string();
  ok = write_atomic(path, bytes, why);
  if (!ok)
    why = "cannot write the checkpoint '" + path + "': " + why;
  if (!all_ok(ok))
    throw OutputError(why.empty() ? "a rank could not write its checkpoint" : why);
  if (rank == 0)
  {
    ok = write_atomic((cdir(dir) / "latest").string(), std::to_string(step) + "\n", why);
    if (!ok)
      why = "cannot write '" + (cdir(dir) / "latest").string() + "': " + why;
    else
      for (const auto& e : fs::directory_iterator(cdir(dir), ec))
      {
        const std::string n = e.path().filename().string();
        if (n.rfind("step", 0) == 0 && n.rfind(fmt::format("step{}.", step), 0) != 0)
          fs::remove(e.path(), ec);
      }
  }
  if (!all_ok(ok))
    throw OutputError(why.empty() ? "cannot write the checkpoint index" : why);
}

bool has_checkpoint(const std::string& dir)
{
  return std::filesystem::exists(cdir(dir) / "latest");
}

namespace
{
/// This rank's part of read_checkpoint (not collective).
CheckpointData read_checkpoint_part(const std::string& dir, int rank, int nranks);
} // namespace

CheckpointData read_checkpoint(const std::string& dir)
{
  int nranks = 1;
  const int rank = mpi_rank(&nranks);
  // Collective (issue 20: a rank whose part was missing left the others waiting in the
  // next collective call, a silent hang): every rank learns whether every rank read its
  // part, and all throw the message of the lowest rank that failed.
  CheckpointData d;
  std::string why;
  try
  {
    d = read_checkpoint_part(dir, rank, nranks);
  }
  catch (const std::exception& e)
  {
    why = e.what();
    if (why.empty())
      why = "unreadable checkpoint";
  }
  int init = 0;
  MPI_Initialized(&init);
  if (!init || nranks == 1)
  {
    if (!why.empty())
      throw CheckpointError(why);
    return d;
  }
  int first_bad = why.empty() ? nranks : rank;
  MPI_Allreduce(MPI_IN_PLACE, &first_bad, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first_bad == nranks)
    return d;
  int n = static_cast<int>(why.size());
  MPI_Bcast(&n, 1, MPI_INT, first_bad, MPI_COMM_WORLD);
  why.resize(std::size_t(n));
  MPI_Bcast(why.data(), n, MPI_CHAR, first_bad, MPI_COMM_WORLD);
  throw CheckpointError(first_bad == 0 ? why
                                       : fmt::format("MPI rank {}: {}", first_bad, why));
}

namespace
{
CheckpointData read_checkpoint_part(const std::string& dir, int rank, int nranks)
{
  const auto latest = cdir(dir) / "latest";
  long step = -1;
  {
    std::ifstream f(latest);
    if (!f)
      throw CheckpointError("no checkpoint in '" + dir + "' (" + latest.string()
                            + " does not exist): nothing to resume");
    f >> step;
    if (!f || step < 0)
      throw CheckpointError("'" + latest.string() + "' does not name a checkpoint step");
  }
  const std::string path = (cdir(dir) / rank_file(step, rank)).string();
  std::ifstream f(path, std::ios::binary);
  if (!f)
  {
    const bool other = std::filesystem::exists(cdir(dir) / rank_file(step, 0));
    throw CheckpointError("cannot read the checkpoint '" + path + "'"
                          + (other ? ": it was written by a run with fewer MPI ranks" : ""));
  }
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string all = ss.str();
  auto corrupt = [&](const std::string& what)
  { return CheckpointError("the checkpoint '" + path + "' is corrupt (" + what + ")"); };
  if (all.compare(0, std::strlen(magic), magic) != 0)
    throw corrupt("not a capsule checkpoint");
  std::size_t p = std::strlen(magic), nl = all.find('\n', p);
  if (nl == std::string::npos)
    throw corrupt("truncated header");
  std::size_t hlen = 0;
  try
  {
    hlen = std::stoul(all.substr(p, nl - p));
  }
  catch (const std::exception&)
  {
    throw corrupt("bad header length");
  }
  if (nl + 1 + hlen + 1 > all.size())
    throw corrupt("truncated header");
  nlohmann::json h;
  try
  {
    h = nlohmann::json::parse(all.substr(nl + 1, hlen));
  }
  catch (const std::exception& e)
  {
    throw corrupt(std::string("header: ") + e.what());
  }
  const std::size_t b0 = nl + 1 + hlen + 1;
  if (h.value("ranks", 0) != nranks)
    throw CheckpointError(fmt::format("the checkpoint in '{}' was written by a run on {} MPI "
                                      "rank(s); resume it on as many (this run has {})",
                                      dir, h.value("ranks", 0), nranks));
  // The part must be this rank's, of this step (issue 36: step76.rank0.bin copied over
  // rank1.bin was accepted, and the run went on from rank 0's state on rank 1).
  if (h.value("rank", -1) != rank || h.value("step", -1L) != step)
    throw CheckpointError(fmt::format(
        "the checkpoint part '{}' holds step {} of MPI rank {}, not step {} of rank {} (a "
        "part copied or renamed?): each rank resumes from its own part",
        path, h.value("step", -1L), h.value("rank", -1), step, rank));
  CheckpointData d;
  d.meta = h["meta"];
  std::size_t off = b0;
  for (const auto& a : h["arrays"])
  {
    const std::size_t n = a.at("size").get<std::size_t>();
    if (off + n * sizeof(double) > all.size())
      throw corrupt("truncated data");
    std::vector<double> v(n);
    std::memcpy(v.data(), all.data() + off, n * sizeof(double));
    off += n * sizeof(double);
    d.arrays[a.at("name").get<std::string>()] = std::move(v);
  }
  if (off != all.size())
    throw corrupt("trailing bytes");
  if (fmt::format("{:016x}", fnv1a(all.data() + b0, all.size() - b0)) != h.value("checksum", ""))
    throw corrupt("checksum mismatch");
  return d;
}
} // namespace

void remove_checkpoint(const std::string& dir)
{
  if (mpi_rank() != 0)
    return;
  std::error_code ec;
  std::filesystem::remove_all(cdir(dir), ec);
}

} // namespace capsule::io
