#include "voxmatch/dist/cluster.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>

#include "voxmatch/core/error.hpp"

#ifdef VOXMATCH_HAVE_MPI
// The C API only: the deprecated C++ bindings would need their own library.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace voxmatch::dist {
namespace {

// Messages longer than this travel in pieces (MPI counts are ints).
constexpr std::size_t kChunkBytes = std::size_t{1} << 30;
constexpr int kTagMessage = 1;
constexpr int kTagGather = 2;

#ifdef VOXMATCH_HAVE_MPI
std::uint64_t hashStep(std::string_view step) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (const char c : step) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}
#endif

// The number in an environment variable, or 0 when it is unset or not a number.
long environmentNumber(const char* name) {
  const char* text = std::getenv(name);
  if (text == nullptr) return 0;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  return end != text && *end == '\0' ? value : 0;
}

bool launchedByMpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_RANK") != nullptr || std::getenv("PMI_SIZE") != nullptr;
}

#ifndef VOXMATCH_HAVE_MPI
long launcherSize() {
  return std::max({environmentNumber("OMPI_COMM_WORLD_SIZE"), environmentNumber("PMI_SIZE"),
                   environmentNumber("PMIX_SIZE"), 1l});
}
#endif

}  // namespace

void Packer::u64(std::uint64_t v) {
  char raw[8];
  std::memcpy(raw, &v, 8);
  bytes_.append(raw, 8);
}

void Packer::f64(double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  u64(bits);
}

void Packer::str(std::string_view s) {
  u64(s.size());
  bytes_.append(s);
}

std::uint64_t Unpacker::u64() {
  if (bytes_.size() - at_ < 8) throw std::runtime_error("message between ranks cut short");
  std::uint64_t v = 0;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

double Unpacker::f64() {
  const std::uint64_t bits = u64();
  double v = 0.0;
  std::memcpy(&v, &bits, 8);
  return v;
}

std::string Unpacker::str() {
  const std::uint64_t n = u64();
  if (bytes_.size() - at_ < n) throw std::runtime_error("message between ranks cut short");
  std::string s(bytes_.substr(at_, n));
  at_ += n;
  return s;
}

std::string packError(const std::exception_ptr& error) {
  Packer p;
  const auto forwarded = [&](const std::string& what, bool internal) {
    p.u64('F');
    p.u64(internal ? 1 : 0);
    p.str(what);
  };
  try {
    std::rethrow_exception(error);
  } catch (const DataError& e) {
    p.u64('D');
    p.str(e.file().string());
    p.u64(e.line());
    p.str(e.message());
    p.str(e.value());
  } catch (const ForwardedError& e) {
    forwarded(e.what(), e.internal());
  } catch (const std::filesystem::filesystem_error& e) {
    const std::filesystem::path& where = e.path1().empty() ? e.path2() : e.path1();
    p.u64('D');
    p.str(where.string());
    p.u64(0);
    p.str(e.code().message());
    p.str("");
  } catch (const OptionError& e) {
    forwarded(e.what(), false);
  } catch (const std::exception& e) {
    forwarded(e.what(), true);
  } catch (...) {
    forwarded("unknown exception", true);
  }
  return p.take();
}

void rethrowPacked(std::string_view bytes) {
  Unpacker u(bytes);
  if (u.u64() == 'D') {
    const std::string file = u.str();
    const std::uint64_t line = u.u64();
    const std::string message = u.str();
    const std::string value = u.str();
    throw DataError(file, line, message, value);
  }
  const bool internal = u.u64() != 0;
  throw ForwardedError(u.str(), internal);
}

Cluster& Cluster::world() {
  static Cluster cluster;
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    if (!launchedByMpi()) {
      if (environmentNumber("SLURM_STEP_NUM_TASKS") > 1) {
        failure = "started by srun with " +
                  std::to_string(environmentNumber("SLURM_STEP_NUM_TASKS")) +
                  " tasks but without MPI: run srun --mpi=pmix (each task would otherwise do the "
                  "whole run)";
      }
      return;
    }
#ifdef VOXMATCH_HAVE_MPI
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &cluster.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &cluster.size_);
    cluster.mpi_ = true;
#else
    if (launcherSize() > 1) {
      failure = "started by an MPI launcher with " + std::to_string(launcherSize()) +
                " processes, but this voxmatch was built without MPI (install libopenmpi-dev "
                "and configure with -DVOXMATCH_MPI=ON)";
    }
#endif
  });
  if (!failure.empty()) throw std::runtime_error(failure);
  return cluster;
}

void Cluster::agree(std::string_view step,
                    const std::function<void(std::uint64_t& failure_key)>& work) {
  std::uint64_t key = 0;
  std::exception_ptr error;
  try {
    work(key);
  } catch (...) {
    error = std::current_exception();
  }
  if (!distributed()) {
    if (error) std::rethrow_exception(error);
    return;
  }
#ifdef VOXMATCH_HAVE_MPI
  const std::uint64_t h = hashStep(step);
  std::uint64_t in[3] = {h, ~h, error ? std::min(key, kNoFailure - 1) : kNoFailure};
  std::uint64_t out[3] = {0, 0, 0};
  MPI_Allreduce(in, out, 3, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
  if (out[0] != ~out[1]) {
    // A rank left the common path (an error only it met): say what this rank knows and stop
    // the job, since the others cannot be waited for.
    if (error) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: rank %d: %s\n", rank_, e.what());
      } catch (...) {
        std::fprintf(stderr, "error: rank %d: unknown exception\n", rank_);
      }
    }
    std::fprintf(stderr,
                 "internal error: rank %d reached step %.*s while another rank was at a "
                 "different step\n",
                 rank_, static_cast<int>(step.size()), step.data());
    abort(70);
  }
  if (out[2] == kNoFailure) return;
  int candidate = error && in[2] == out[2] ? rank_ : size_;
  int first = size_;
  MPI_Allreduce(&candidate, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  std::string packed = rank_ == first ? packError(error) : std::string();
  std::uint64_t n = packed.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, first, MPI_COMM_WORLD);
  packed.resize(n);
  MPI_Bcast(packed.data(), static_cast<int>(n), MPI_CHAR, first, MPI_COMM_WORLD);
  rethrowPacked(packed);
#else
  (void)step;
#endif
}

void Cluster::agree(std::string_view step, const std::function<void()>& work) {
  agree(step, [&](std::uint64_t&) { work(); });
}

std::string Cluster::broadcast(std::string bytes) const {
  if (!distributed()) return bytes;
#ifdef VOXMATCH_HAVE_MPI
  std::uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  bytes.resize(n);
  for (std::size_t at = 0; at < n; at += kChunkBytes) {
    MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kChunkBytes, n - at)), MPI_CHAR, 0,
              MPI_COMM_WORLD);
  }
#endif
  return bytes;
}

std::uint64_t Cluster::broadcast(std::uint64_t value) const {
#ifdef VOXMATCH_HAVE_MPI
  if (distributed()) MPI_Bcast(&value, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
#endif
  return value;
}

namespace {

#ifdef VOXMATCH_HAVE_MPI
void sendBytes(int to, int tag, const std::string& bytes) {
  std::uint64_t n = bytes.size();
  MPI_Send(&n, 1, MPI_UINT64_T, to, tag, MPI_COMM_WORLD);
  for (std::size_t at = 0; at < n; at += kChunkBytes) {
    MPI_Send(bytes.data() + at, static_cast<int>(std::min(kChunkBytes, n - at)), MPI_CHAR, to, tag,
             MPI_COMM_WORLD);
  }
}

std::string receiveBytes(int from, int tag) {
  std::uint64_t n = 0;
  MPI_Recv(&n, 1, MPI_UINT64_T, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::string bytes(n, '\0');
  for (std::size_t at = 0; at < n; at += kChunkBytes) {
    MPI_Recv(bytes.data() + at, static_cast<int>(std::min(kChunkBytes, n - at)), MPI_CHAR, from,
             tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  return bytes;
}
#endif

}  // namespace

std::vector<std::string> Cluster::gather(const std::string& bytes) const {
  if (!distributed()) return {bytes};
  std::vector<std::string> all;
#ifdef VOXMATCH_HAVE_MPI
  if (root()) {
    all.push_back(bytes);
    for (int r = 1; r < size_; ++r) all.push_back(receiveBytes(r, kTagGather));
  } else {
    sendBytes(0, kTagGather, bytes);
  }
#endif
  return all;
}

void Cluster::send(int to, const std::string& bytes) const {
  if (to < 0 || to >= size_ || to == rank_) throw std::invalid_argument("send: no such peer rank");
#ifdef VOXMATCH_HAVE_MPI
  sendBytes(to, kTagMessage, bytes);
#else
  (void)bytes;
#endif
}

std::string Cluster::receive(int from) const {
  if (from < 0 || from >= size_ || from == rank_) {
    throw std::invalid_argument("receive: no such peer rank");
  }
#ifdef VOXMATCH_HAVE_MPI
  return receiveBytes(from, kTagMessage);
#else
  return {};
#endif
}

int Cluster::finish(int root_exit_code) {
  int code = root_exit_code;
#ifdef VOXMATCH_HAVE_MPI
  if (mpi_) {
    MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    mpi_ = false;
    size_ = 1;
  }
#endif
  return code;
}

void Cluster::abort(int exit_code) const {
#ifdef VOXMATCH_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, exit_code);
#endif
  std::cerr.flush();
  std::_Exit(exit_code);
}

}  // namespace voxmatch::dist
